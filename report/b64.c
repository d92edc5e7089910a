/* b64.c — base64 (RFC 4648, with padding) for the images index.html embeds as data: URIs. */
#include "internal.h"

#include <stdlib.h>

char *rp_base64(const unsigned char *p, size_t n)
{
    static const char tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char *out = malloc(4 * ((n + 2) / 3) + 1);
    if (!out)
        return NULL;
    size_t k = 0, j = 0;
    for (; k + 2 < n; k += 3) {
        unsigned v = (unsigned)p[k] << 16 | (unsigned)p[k + 1] << 8 | p[k + 2];
        out[j++] = tab[v >> 18 & 63];
        out[j++] = tab[v >> 12 & 63];
        out[j++] = tab[v >> 6 & 63];
        out[j++] = tab[v & 63];
    }
    if (k < n) {
        unsigned v = (unsigned)p[k] << 16 | (k + 1 < n ? (unsigned)p[k + 1] << 8 : 0);
        out[j++] = tab[v >> 18 & 63];
        out[j++] = tab[v >> 12 & 63];
        out[j++] = k + 1 < n ? tab[v >> 6 & 63] : '=';
        out[j++] = '=';
    }
    out[j] = 0;
    return out;
}
