/* hash.c — the content hash of the stage runner: 64-bit FNV-1a over a canonical byte
 * stream (integers and doubles as 8 little-endian bytes, strings length-prefixed so that
 * ("ab","c") and ("a","bc") differ). Not cryptographic: it tells "same inputs" from
 * "changed inputs", nothing more. */
#include "post.h"

#include <stdio.h>
#include <string.h>

void gn_hash_init(gn_hash *h)
{
    h->h = 0xcbf29ce484222325ull;
}

void gn_hash_bytes(gn_hash *h, const void *p, size_t n)
{
    const unsigned char *b = p;
    uint64_t x = h->h;
    for (size_t k = 0; k < n; k++) {
        x ^= b[k];
        x *= 0x100000001b3ull;
    }
    h->h = x;
}

void gn_hash_u64(gn_hash *h, uint64_t v)
{
    unsigned char b[8];
    for (int k = 0; k < 8; k++)
        b[k] = (unsigned char)(v >> (8 * k));
    gn_hash_bytes(h, b, 8);
}

void gn_hash_f64(gn_hash *h, double v)
{
    uint64_t u;
    if (v == 0)
        v = 0; /* -0 and +0 hash alike */
    memcpy(&u, &v, sizeof u);
    gn_hash_u64(h, u);
}

void gn_hash_str(gn_hash *h, const char *s)
{
    if (!s) {
        gn_hash_u64(h, UINT64_MAX);
        return;
    }
    size_t n = strlen(s);
    gn_hash_u64(h, n);
    gn_hash_bytes(h, s, n);
}

void gn_hash_hex(uint64_t v, char out[17])
{
    snprintf(out, 17, "%016llx", (unsigned long long)v);
}
