/* ttree_text.c — a gn_ttree as RADIANCE ScatteringData text (bsdf.h gn_ttree_text): tokens
 * "{", "}" and values printed "%.4g" (zero and negative zero as "0"), one blank between
 * tokens, none before the first or after the last. Branch children in index order, leaf
 * values in leaf order — both already the storage order. Iterative (explicit stack), so
 * deep trees cost no C stack. */
#include "ttree_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Length of one value's text, written to buf (≥ 32 bytes) if buf is not NULL. */
static size_t val_text(float v, char *buf)
{
    char tmp[32];
    char *b = buf ? buf : tmp;
    if (v == 0) {
        b[0] = '0';
        b[1] = 0;
        return 1;
    }
    int n = gn_tt_fmt_g((double)v, 4, b); /* = snprintf "%.4g" (ttree_fmt.c) */
    return n > 0 ? (size_t)n : 0;
}

/* Visit the tree depth first in text order, appending to out (if not NULL) and counting
 * bytes. Returns the length, or (size_t)−1 on out of memory for the stack. */
static size_t walk(const gn_ttree *t, char *out)
{
    if (t->nnodes == 0)
        return 0;
    int nk = gn_tt_nkids(t);
    /* stack of (node, next child); depth ≤ 64 */
    size_t node[72];
    int next[72];
    int sp = 0;
    size_t len = 0;
    int first = 1;
#define PUT(s, l)                                                                          \
    do {                                                                                   \
        if (!first) {                                                                      \
            if (out)                                                                       \
                out[len] = ' ';                                                            \
            len++;                                                                         \
        }                                                                                  \
        first = 0;                                                                         \
        if (out)                                                                           \
            memcpy(out + len, (s), (l));                                                   \
        len += (l);                                                                        \
    } while (0)
    node[0] = 0;
    next[0] = -1;
    sp = 1;
    while (sp > 0) {
        size_t n = node[sp - 1];
        if (next[sp - 1] < 0) { /* entering n */
            PUT("{", 1);
            next[sp - 1] = 0;
            if (t->kid[n] < 0) {
                size_t nv = (size_t)1 << (t->rank * t->lg[n]);
                char b[32];
                for (size_t k = 0; k < nv; k++) {
                    size_t l = val_text(t->val[t->off[n] + k], b);
                    PUT(b, l);
                }
                PUT("}", 1);
                sp--;
                continue;
            }
        }
        if (next[sp - 1] == nk) {
            PUT("}", 1);
            sp--;
            continue;
        }
        if (sp >= 70)
            return (size_t)-1;
        node[sp] = (size_t)t->kid[n] + (size_t)next[sp - 1];
        next[sp - 1]++;
        next[sp] = -1;
        sp++;
    }
#undef PUT
    return len;
}

size_t gn_ttree_text_bytes(const gn_ttree *t)
{
    size_t n = walk(t, NULL);
    return n == (size_t)-1 ? 0 : n;
}

char *gn_ttree_text(const gn_ttree *t, size_t *len)
{
    size_t n = walk(t, NULL);
    if (n == (size_t)-1)
        return NULL;
    char *s = malloc(n + 1);
    if (!s)
        return NULL;
    walk(t, s);
    s[n] = 0;
    if (len)
        *len = n;
    return s;
}
