/* ttree_internal.h — growing a gn_ttree node by node, for the builder (ttree_build*.c) and
 * the ScatteringData parser: append nodes (kid −1, lg 0, off 0, i.e. empty leaves) and
 * value slots (0) to the tree's arrays, amortised doubling. Not part of bsdf.h. */
#ifndef GN_TTREE_INTERNAL_H
#define GN_TTREE_INTERNAL_H

#include "bsdf.h"

/* Append n nodes; *first gets the index of the first one. Returns 0 or GN_ENOMEM (the
 * tree is unchanged then). Pointers into kid/lg/off may move. */
int gn_tt_add_nodes(gn_ttree *t, size_t n, size_t *first);

/* Append n values (zeroed); *first gets the offset of the first one. 0 or GN_ENOMEM. */
int gn_tt_add_values(gn_ttree *t, size_t n, size_t *first);

/* ttree_fmt.c: v as snprintf(buf, 32, "%.*g", prec, v) prints it, byte for byte (buf ≥ 32
 * bytes), without printf on the common path; returns the length. */
int gn_tt_fmt_g(double v, int prec, char *buf);

/* strtod / strtof of that text: v rounded to prec significant digits, exactly as the
 * snprintf-then-parse round trip gives it. */
double gn_tt_round_g(double v, int prec);
float gn_tt_round_gf(float v, int prec);

/* Number of children of a branch, 2^rank. */
static inline int gn_tt_nkids(const gn_ttree *t)
{
    return 1 << t->rank;
}

#endif
