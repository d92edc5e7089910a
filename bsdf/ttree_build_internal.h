/* ttree_build_internal.h — what the tensor-tree builder's files share (not public):
 *
 *   ttree_sample.c  a grid position → the direction pair the reader maps there, the
 *                   (optionally reciprocity-averaged) source value, the query weights;
 *   ttree_master.c  the "master" tree: an adaptive top-down subdivision holding, per node,
 *                   the cell mean and the weighted squared error of collapsing it, built
 *                   by threads over the top cells, mirrored for TT4 reciprocity;
 *   ttree_prune.c   byte-optimal pruning of the master (Lagrangian DP), lookup in the
 *                   pruned master, packing into a gn_ttree with leaf grids;
 *   ttree_holdout.c held-out direction pairs and the relative RMS / reciprocity gap;
 *   ttree_build.c   gn_ttree_build: options, the choice of depth and tolerance, stats.
 *
 * Grid coordinates are RADIANCE's (bsdf.h gn_ttree_pos): TT4 x = (square(−in), square(out)),
 * TT3 x = (0.5 − 1e-6 − sin θin / 2, square(out rotated so that in = (−sin θ, 0, ±cos θ))). */
#ifndef GN_TTREE_BUILD_INTERNAL_H
#define GN_TTREE_BUILD_INTERNAL_H

#include "ttree_internal.h"

#include <stdint.h>

#define TT_FTINY 1e-6 /* RADIANCE's FTINY in TT3's dimension 0 */
#define TT_LEPS 1e-3  /* the log error's offset: ln((t + ε)/(f + ε)), as post/heldout.c */

/* What is tabulated: a component of a source in the grid coordinates of one rank. */
typedef struct tt_fn {
    const gn_bsdf_src *src;
    int rank;
    double zi, zo; /* +1 / −1: the side of in and of out */
    int recip;     /* reciprocal tree (reflection, opts.reciprocal): TT4 mirror cells, symmetric
                      weights, and values averaged over f(i,o) and f(o,i) ... */
    int src_recip; /* ... unless the source is reciprocal itself (opts.src_reciprocal):
                      then f(i,o) alone, one evaluation per sample */
    /* 1 / ∫ f² over out per incident position, on a grid of nq columns (TT3: along
     * dimension 0's lower half; TT4: nq × nq incident cells): each incidence counts the
     * same in the weights, as in a held-out error normalised per incidence. NULL: 1. */
    const double *qinv;
    int nq;
    /* TT4: per level 0 … wt_lg, per 2-D cell (a·2^L + b) of one argument's square: its
     * inv-cos factor × qinv and its centre's direction (x, y, z), 4 doubles — tt_weight's
     * inputs, tabulated once (tt_wtab_make) instead of mapped per node. NULL: computed. */
    double *wt[9];
    int wt_lg;
} tt_fn;

/* The direction pair of grid position x (rank coordinates). */
void tt_dirs(const tt_fn *fn, const double *x, double i[3], double o[3]);

/* Values at n positions x[k·rank …] into v[k]; positions that share their incident
 * coordinates consecutively use one source slice. *evals counts source evaluations. */
void tt_eval(const tt_fn *fn, int n, const double *x, double *v, size_t *evals);

/* Values on a product grid: ni incident positions xi (rank − 2 coordinates each) × no out
 * positions xo (2 each) into v[a·no + b]; each out direction is mapped once, each incident
 * position gets one slice. scratch holds 3·no doubles. */
void tt_eval_grid(const tt_fn *fn, int ni, const double *xi, int no, const double *xo,
                  double *v, double *scratch, size_t *evals);

/* Query weight of a cell (lo, width w in every dimension): the held-out measure
 * relative to the grid's volume — TT3 uniform in θin (Δθ/(π·Δx0)), TT4 uniform in solid
 * angle for in (1/cos θ, and for reciprocal trees the mean of the in and out factors so
 * that partner cells weigh the same, × 29 where the in and out centres lie within 15° of
 * mirroring each other: the held-out pairs' peak cap). */
double tt_weight(const tt_fn *fn, const double *lo, double w);

/* Tabulate fn->wt for levels 0 … lg (after fn->qinv is set; TT4 only, else a no-op).
 * tt_weight gives the same values with or without it. 0 or GN_ENOMEM; tt_wtab_free. */
int tt_wtab_make(tt_fn *fn, int lg);
void tt_wtab_free(tt_fn *fn);

/* ------------------------------------------------------------------ master tree */

typedef struct tt_mnode {
    int32_t kid;  /* ≥ 0: first of 2^rank children; −1: leaf */
    int32_t mir;  /* ≥ 0: this node is the TT4 reciprocity mirror of node mir */
    float m;      /* cell mean (children's mean for a branch) */
    float e;      /* weighted squared error of replacing the subtree by m */
    float sv;     /* the split metric of the cell's 2^rank samples: the cell splits when
                     sv > thr (−1: never at this level by the other rules, +inf: always) */
    float m2, e2; /* TT4: m to one digit fewer (where within 1 % of m) and the
                     collapse error with it (the pruning prints it where the bytes saved
                     outweigh the error); TT3 and otherwise: m, e */
    float lb;     /* leaf: mean of ln(f + TT_LEPS) over its samples (branch: Σ W·ln / Σ W) */
    float el;     /* weighted squared log error W·mean ln²((f + ε)/(m + ε)) of replacing the
                     subtree by m (ε = TT_LEPS; the pruning adds it × tt_master.lk to e) */
    uint8_t len;  /* text length of m as printed ("%.4g") */
    uint8_t len2; /* text length of m2 */
    uint8_t level;
} tt_mnode;

typedef struct tt_master {
    int rank;
    tt_fn fn;
    int max_lg, min_lg; /* deepest level; levels above min_lg are always split */
    int uni_lg;         /* from this level on, only cells whose samples vary by more than
                           35 % of the mean (the lobe) split further (= max_lg: none) */
    double thr;         /* split a cell when its weighted variance estimate exceeds thr */
    double ss_abs;      /* super-sample a leaf when max − min > 0.35·(|mean| + ss_abs) */
    size_t n, cap;
    tt_mnode *nd;       /* node 0 the root */
    double qtot;        /* Σ weight·vol·f² over the domain (the relative-error scale) */
    size_t evals;
    size_t work_bytes;  /* peak of the builder's own buffers (master + per-thread) */
    size_t node_cap;    /* 0: none; else no cell splits once the master (with the pools in
                           flight) holds node_cap nodes — then capped is set, and a refined
                           master no longer equals a direct build */
    int capped;
    int digits;         /* significant digits the values keep (gn_ttree_opts.digits, 2…4) */
    double lk;          /* weight of the log error el against e, in the split metric (a cell
                           also splits when lk·W·var(ln(f + ε)) > thr) and in the pruning's
                           cost e + lk·el; 0: squared absolute errors only */
} tt_master;

/* Estimate qtot from a coarse uniform grid (2^(rank·lg) points) before building. */
double tt_qtot_estimate(const tt_fn *fn, int lg, size_t *evals);

/* Fill fn->qinv (malloc'd, caller frees) from a pre-pass: nq incident columns (TT3) or
 * nq² cells (TT4) × an nout² out grid. 0 or GN_ENOMEM. */
int tt_qinv_make(tt_fn *fn, int nq, int nout, double **qinv, size_t *evals);

/* Build the master over nthreads threads; progress (may be NULL) gets fractions in
 * [0, 1]. 0 or GN_ENOMEM. */
int tt_master_build(tt_master *ms, int nthreads, void (*progress)(void *, double), void *pctx);
void tt_master_free(tt_master *ms);

/* Refine a built master in place to the lower threshold thr (≤ ms->thr): every leaf whose
 * sv now exceeds thr is split down as tt_master_build would, and the branch values and
 * errors are recomputed. The result equals, node for node (not in array order), the master
 * tt_master_build gives at thr: the split rule is monotone in thr and a leaf's value
 * depends on its own samples only. 0 or GN_ENOMEM (the master is then unusable). */
int tt_master_refine(tt_master *ms, double thr, int nthreads, void (*progress)(void *, double),
                     void *pctx);

/* ------------------------------------------------------------------ pruning */

/* Leaf marks of the pruned tree for Lagrange multiplier lam (bytes cost lam each) and a
 * depth limit: mark[n] bit 0 where the pruned tree has a leaf, bit 2 where that leaf's
 * value is printed with one digit fewer (m2). Returns the estimated text
 * bytes; *err gets the summed collapse error. */
double tt_prune(const tt_master *ms, double lam, int max_lg, uint8_t *mark, double *cost,
                double *err);

/* Value of the pruned master at grid position x. */
double tt_prune_lookup(const tt_master *ms, const uint8_t *mark, const double *x);

/* Emit the pruned master as a gn_ttree (leaf grids where they are smaller). */
int tt_pack(const tt_master *ms, const uint8_t *mark, gn_ttree *t);

/* TT3: give the four cells that meet at the out square's centre (0.5, 0.5) in each
 * incident column their mean (unweighted: each quadrant is a quarter of the azimuths). A query whose other direction is exactly
 * normal (RADIANCE's reversed order at θi = 0, or θo = 0) lands at that corner, where
 * the reader always takes the upper quadrant — for small θi the one holding the mirror
 * peak — instead of the average a direction a hair off normal gets as its azimuth turns:
 * walter-iso R(0°) read +9 % high. The means are rounded to `digits` significant digits
 * (what the text gives back), fewer where needed, as a value is never replaced by a longer
 * text (the size bound holds). Rank 4: no-op. 0 or GN_ENOMEM. */
int tt_centre_even(gn_ttree *t, int digits);

/* ------------------------------------------------------------------ held-out pairs */

typedef struct tt_holdout {
    int n, rank, per; /* per: consecutive pairs of one incidence */
    double *pos_a, *pos_b; /* grid positions in the two argument orders (rank each) */
    double *f, *fb;        /* source value f(i,o), and f(o,i) for the second order */
    int two;               /* reflection: both orders queried */
} tt_holdout;

/* n pairs for part: incident directions uniform (TT3: in θ ≤ 85°; TT4: in solid angle to
 * 85°), half of the out directions uniform in projected solid angle over the part's
 * hemisphere, half within 15° of the source's maximum for that incidence (found by a
 * grid search); seeded, independent of the build. */
int tt_holdout_make(tt_holdout *h, const tt_fn *fn, int n, uint64_t seed, size_t *evals);
void tt_holdout_free(tt_holdout *h);

/* Relative RMS in the worse order: *rel_rms per incidence, √(mean over incidences of
 * Σ(t−f)²/Σf²) (every incidence counts alike; a global figure is dominated by the most
 * grazing incidences' peaks), *global √(Σ(t−f)²/Σf²) over all pairs; the largest relative
 * gap |ta − tb|/max(ta, tb) between the orders and its RMS form
 * √(Σ(ta−tb)²/Σ((ta+tb)/2)²), of the value function look(ctx, pos). Outputs other than
 * rel_rms may be NULL. */
void tt_holdout_score(const tt_holdout *h, double (*look)(const void *, const double *),
                      const void *ctx, double *rel_rms, double *global, double *gap,
                      double *gap_rms);

#endif
