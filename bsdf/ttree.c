/* ttree.c — the in-memory RADIANCE tensor tree (bsdf.h gn_ttree): storage, lookup of the
 * cell holding a grid position (no interpolation, as bsdf_t.c SDlookupTre), and the grid
 * position of a direction pair exactly as the reader computes it (SDqueryTre). The text
 * form is in ttree_text.c, the builder in ttree_build*.c. */
#include "ttree_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void gn_ttree_init(gn_ttree *t, int rank)
{
    memset(t, 0, sizeof *t);
    t->rank = rank;
}

void gn_ttree_free(gn_ttree *t)
{
    int rank = t->rank;
    free(t->kid);
    free(t->lg);
    free(t->off);
    free(t->val);
    gn_ttree_init(t, rank);
}

int gn_tt_add_nodes(gn_ttree *t, size_t n, size_t *first)
{
    if (t->nnodes + n > t->capnodes) {
        size_t cap = t->capnodes ? t->capnodes : 64;
        while (cap < t->nnodes + n)
            cap *= 2;
        int32_t *kid = realloc(t->kid, cap * sizeof *kid);
        if (!kid)
            return GN_ENOMEM;
        t->kid = kid;
        uint8_t *lg = realloc(t->lg, cap * sizeof *lg);
        if (!lg)
            return GN_ENOMEM;
        t->lg = lg;
        size_t *off = realloc(t->off, cap * sizeof *off);
        if (!off)
            return GN_ENOMEM;
        t->off = off;
        t->capnodes = cap;
    }
    for (size_t k = t->nnodes; k < t->nnodes + n; k++) {
        t->kid[k] = -1;
        t->lg[k] = 0;
        t->off[k] = 0;
    }
    *first = t->nnodes;
    t->nnodes += n;
    return 0;
}

int gn_tt_add_values(gn_ttree *t, size_t n, size_t *first)
{
    if (t->nval + n > t->capval) {
        size_t cap = t->capval ? t->capval : 256;
        while (cap < t->nval + n)
            cap *= 2;
        float *v = realloc(t->val, cap * sizeof *v);
        if (!v)
            return GN_ENOMEM;
        t->val = v;
        t->capval = cap;
    }
    memset(t->val + t->nval, 0, n * sizeof *t->val);
    *first = t->nval;
    t->nval += n;
    return 0;
}

/* Walk down as SDlookupTre does: at a branch, double every coordinate and take the upper
 * half where it reaches 1 (exact in binary), then index the leaf grid with dimension 0
 * most significant. */
double gn_ttree_lookup(const gn_ttree *t, const double *pos)
{
    double p[4];
    if (t->nnodes == 0 || t->rank < 1 || t->rank > 4)
        return 0;
    for (int d = 0; d < t->rank; d++) {
        double x = pos[d];
        if (!(x >= 0))
            x = 0; /* also NaN */
        if (x >= 1)
            x = nextafter(1.0, 0.0);
        p[d] = x;
    }
    size_t n = 0;
    while (t->kid[n] >= 0) {
        int c = 0;
        for (int d = 0; d < t->rank; d++) {
            double s = 2 * p[d];
            int up = s >= 1;
            c |= up << d;
            p[d] = s - up;
        }
        n = (size_t)t->kid[n] + (size_t)c;
    }
    size_t side = (size_t)1 << t->lg[n], idx = 0;
    for (int d = 0; d < t->rank; d++) {
        size_t k = (size_t)(p[d] * (double)side);
        if (k >= side)
            k = side - 1;
        idx = idx * side + k;
    }
    double v = t->val[t->off[n] + idx];
    return v > 0 ? v : 0;
}

/* SDqueryTre's grid position, including its (0.5 − FTINY) offset on TT3's dimension 0
 * (FTINY = 1e-6 in a double-precision RADIANCE build), which keeps normal incidence in
 * the lower half, and spinvector's rotation formula (skipped for a zero angle). */
void gn_ttree_pos(int rank, const double in[3], const double out[3], double pos[4])
{
    if (rank == 3) {
        double a = -atan2(-in[1], -in[0]);
        double rx = out[0], ry = out[1];
        if (a != 0) {
            double c = cos(a), s = sin(a);
            rx = out[0] * c - out[1] * s;
            ry = out[1] * c + out[0] * s;
        }
        pos[0] = (0.5 - 1e-6) - 0.5 * sqrt(in[0] * in[0] + in[1] * in[1]);
        gn_sc_disk_to_square(rx, ry, pos + 1);
        pos[3] = 0;
    } else {
        gn_sc_disk_to_square(-in[0], -in[1], pos);
        gn_sc_disk_to_square(out[0], out[1], pos + 2);
    }
}
