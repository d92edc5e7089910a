/* tt_common.h — what the tensor-tree tests share: the walter-iso and aniso parameters of
 * tests/data/gen_mountain.c, building a tree of a gn_walter source, the tree's
 * directional albedo at an incident grid position by summing cell values × projected
 * solid angle (π × area) over a regular out grid finer than every leaf (so the sum is the
 * exact Σ cell mean × cell measure), a progress recorder, and the usual set-up of a
 * tree build from one of the parameter sets. */
#ifndef GN_TT_COMMON_H
#define GN_TT_COMMON_H

#include "bsdf.h"
#include "check.h"

static const gn_walter_params TT_ISO = { .model = GN_MODEL_WALTER, .kd = 0.02, .ksr = 0.9,
                                         .f0r = 0.04, .alpha_r = 0.08, .alpha_rx = 0.08,
                                         .alpha_ry = 0.08, .kst = 0.85, .f0t = 0.04,
                                         .alpha_t = 0.15, .eta_i = 1, .eta_o = 1.5, .kdt = 0 };
static const gn_walter_params TT_ANISO = { .model = GN_MODEL_ANISO, .kd = 0.02, .ksr = 0.9,
                                           .f0r = 0.04, .alpha_r = 0.08, .alpha_rx = 0.05,
                                           .alpha_ry = 0.2, .kst = 0.85, .f0t = 0.04,
                                           .alpha_t = 0.15, .eta_i = 1, .eta_o = 1.5,
                                           .kdt = 0 };

/* A build of rank R from the model p on 2 threads: the model in *w, its source in *src,
 * the default options with that rank in *o (a failure is a CHECK failure). */
static inline void tt_setup(const gn_walter_params *p, int R, gn_walter *w, gn_bsdf_src *src,
                            gn_ttree_opts *o)
{
    CHECK(gn_walter_init(w, p, NULL) == 0);
    gn_walter_src(w, src);
    gn_ttree_opts_default(o);
    o->rank = R;
    o->nthreads = 2;
}

typedef struct tt_prog {
    int calls, monotone;
    double last;
} tt_prog;

static inline void tt_prog_cb(void *ctx, double f)
{
    tt_prog *p = ctx;
    if (f < p->last || f < 0 || f > 1)
        p->monotone = 0;
    p->last = f;
    p->calls++;
}

/* Σ over an n × n out grid of tree(x_in, out) · π/n² (rank 3: x_in[0]; rank 4: x_in[0..1]). */
static inline double tt_tree_albedo(const gn_ttree *t, const double *xin, int n)
{
    double s = 0, pos[4];
    int R = t->rank;
    for (int d = 0; d < R - 2; d++)
        pos[d] = xin[d];
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            pos[R - 2] = (a + 0.5) / n;
            pos[R - 1] = (b + 0.5) / n;
            s += gn_ttree_lookup(t, pos);
        }
    return s * M_PI / ((double)n * n);
}

#endif
