/* ttree_sample.c — the tensor-tree builder's view of a source: the direction pair that
 * RADIANCE's reader maps to a grid position (the inverse of gn_ttree_pos), source values
 * there (one slice per incident position when the source has slices; the mean of both
 * argument orders for a reciprocal reflection tree, unless the source is reciprocal
 * itself), and the weight of a cell under the
 * held-out query measure. See ttree_build_internal.h. */
#include "ttree_build_internal.h"

#include <math.h>
#include <stdlib.h>

/* max(0, v), NaN as 0: fmax(0, v) without libm's call (1 − x is never −0 here). */
static inline double pos0(double v)
{
    return v > 0 ? v : 0;
}

void tt_dirs(const tt_fn *fn, const double *x, double i[3], double o[3])
{
    double d[2];
    if (fn->rank == 3) {
        double s = 1 - 2 * TT_FTINY - 2 * x[0];
        s = s < 0 ? 0 : s > 1 ? 1 : s;
        i[0] = -s;
        i[1] = 0;
        i[2] = fn->zi * sqrt(pos0(1 - s * s));
        gn_sc_square_to_disk(x[1], x[2], d);
    } else {
        gn_sc_square_to_disk(x[0], x[1], d);
        i[0] = -d[0];
        i[1] = -d[1];
        i[2] = fn->zi * sqrt(pos0(1 - d[0] * d[0] - d[1] * d[1]));
        gn_sc_square_to_disk(x[2], x[3], d);
    }
    o[0] = d[0];
    o[1] = d[1];
    o[2] = fn->zo * sqrt(pos0(1 - d[0] * d[0] - d[1] * d[1]));
}

void tt_eval(const tt_fn *fn, int n, const double *x, double *v, size_t *evals)
{
    const gn_bsdf_src *src = fn->src;
    int R = fn->rank, ninc = R == 3 ? 1 : 2;
    int k = 0;
    while (k < n) {
        /* the run of positions with the same incident coordinates */
        int e = k + 1;
        while (e < n && x[e * R] == x[k * R] && (ninc == 1 || x[e * R + 1] == x[k * R + 1]))
            e++;
        double i[3], o[3];
        tt_dirs(fn, x + k * R, i, o);
        void *sl = (src->slice_new && e - k > 1) ? src->slice_new(src->ctx, i) : NULL;
        for (int j = k; j < e; j++) {
            tt_dirs(fn, x + j * R, i, o);
            double f = sl ? src->slice_eval(sl, o) : src->eval(src->ctx, i, o);
            if (fn->recip && !fn->src_recip) {
                f = 0.5 * (f + src->eval(src->ctx, o, i));
                (*evals)++;
            }
            v[j] = isfinite(f) ? f : 0;
            (*evals)++;
        }
        if (sl)
            src->slice_free(sl);
        k = e;
    }
}

void tt_eval_grid(const tt_fn *fn, int ni, const double *xi, int no, const double *xo,
                  double *v, double *scratch, size_t *evals)
{
    const gn_bsdf_src *src = fn->src;
    int R = fn->rank;
    for (int b = 0; b < no; b++) { /* the out directions, once */
        double d[2], *o = scratch + 3 * b;
        gn_sc_square_to_disk(xo[2 * b], xo[2 * b + 1], d);
        o[0] = d[0];
        o[1] = d[1];
        o[2] = fn->zo * sqrt(pos0(1 - d[0] * d[0] - d[1] * d[1]));
    }
    for (int a = 0; a < ni; a++) {
        double i[3], x[4] = { 0, 0, 0.5, 0.5 }, dummy[3];
        for (int d = 0; d < R - 2; d++)
            x[d] = xi[a * (R - 2) + d];
        if (R == 3) { /* tt_dirs' incident direction, without its unused out one */
            double s = 1 - 2 * TT_FTINY - 2 * x[0];
            s = s < 0 ? 0 : s > 1 ? 1 : s;
            i[0] = -s;
            i[1] = 0;
            i[2] = fn->zi * sqrt(pos0(1 - s * s));
        } else {
            tt_dirs(fn, x, i, dummy);
        }
        void *sl = (src->slice_new && no > 1) ? src->slice_new(src->ctx, i) : NULL;
        for (int b = 0; b < no; b++) {
            const double *o = scratch + 3 * b;
            double f = sl ? src->slice_eval(sl, o) : src->eval(src->ctx, i, o);
            if (fn->recip && !fn->src_recip) {
                f = 0.5 * (f + src->eval(src->ctx, o, i));
                (*evals)++;
            }
            v[a * no + b] = isfinite(f) ? f : 0;
            (*evals)++;
        }
        if (sl)
            src->slice_free(sl);
    }
}

/* Mean of 1/cos θ (cos clamped at 0.1) over a 2×2 stratification of a square cell, / 2
 * (its mean over the disk is 2). */
static double inv_cos_mean(double x0, double x1, double w)
{
    double s = 0, d[2];
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++) {
            gn_sc_square_to_disk(x0 + (a + 0.5) * w / 2, x1 + (b + 0.5) * w / 2, d);
            double c = sqrt(fmax(0, 1 - d[0] * d[0] - d[1] * d[1]));
            s += 1 / fmax(c, 0.1);
        }
    return s / 8;
}

/* Held-out pairs crowd the peak: half of them lie within 15° of it, 28× the density of
 * the uniform half (solid angle 2π(1 − cos 15°) against 2π(1 − cos 88°)). For reflection
 * the peak is near the mirror direction, whose grid position is the incident one
 * (disk2square(−i.xy) = disk2square(mirror.xy)): a cell whose in and out centres are
 * within 15° of mirroring each other weighs 1 + 28 (symmetric in in and out, so partner
 * cells weigh the same). */
static double cap_factor(const double *lo, double w)
{
    double di[2], dout[2];
    gn_sc_square_to_disk(lo[0] + w / 2, lo[1] + w / 2, di);
    gn_sc_square_to_disk(lo[2] + w / 2, lo[3] + w / 2, dout);
    double zi = sqrt(fmax(0, 1 - di[0] * di[0] - di[1] * di[1]));
    double zo = sqrt(fmax(0, 1 - dout[0] * dout[0] - dout[1] * dout[1]));
    double c = di[0] * dout[0] + di[1] * dout[1] + zi * zo; /* mirror(i) · o */
    return c >= cos(15 * M_PI / 180) ? 1 + 28 : 1;
}

/* The per-incidence normalisation at incident position (x0[, x1]) (nearest column). */
static double qinv_at(const tt_fn *fn, double x0, double x1)
{
    if (!fn->qinv)
        return 1;
    int nq = fn->nq;
    if (fn->rank == 3) {
        int k = (int)(x0 * 2 * nq);
        k = k < 0 ? 0 : k >= nq ? nq - 1 : k;
        return fn->qinv[k];
    }
    int a = (int)(x0 * nq), b = (int)(x1 * nq);
    a = a < 0 ? 0 : a >= nq ? nq - 1 : a;
    b = b < 0 ? 0 : b >= nq ? nq - 1 : b;
    return fn->qinv[a * nq + b];
}

/* The inputs of one argument's factor for 2-D cell (x0, x1, width w): inv-cos mean ×
 * qinv, and the centre's direction. */
static void wt_cell(const tt_fn *fn, double x0, double x1, double w, double out[4])
{
    double d[2];
    out[0] = inv_cos_mean(x0, x1, w) * qinv_at(fn, x0 + w / 2, x1 + w / 2);
    gn_sc_square_to_disk(x0 + w / 2, x1 + w / 2, d);
    out[1] = d[0];
    out[2] = d[1];
    out[3] = sqrt(fmax(0, 1 - d[0] * d[0] - d[1] * d[1]));
}

/* The tabulated entry of 2-D cell (x0, x1, width w), or NULL (not tabulated). */
static const double *wt_at(const tt_fn *fn, double x0, double x1, double w)
{
    int L = -ilogb(w);
    if (L < 0 || L > fn->wt_lg || !fn->wt[L] || ldexp(1.0, -L) != w)
        return NULL;
    size_t side = (size_t)1 << L, a = (size_t)(x0 / w), b = (size_t)(x1 / w);
    if (a >= side || b >= side)
        return NULL;
    return fn->wt[L] + 4 * (a * side + b);
}

int tt_wtab_make(tt_fn *fn, int lg)
{
    for (int L = 0; L < 9; L++)
        fn->wt[L] = NULL;
    fn->wt_lg = -1;
    if (fn->rank != 4)
        return 0;
    lg = lg > 8 ? 8 : lg;
    for (int L = 0; L <= lg; L++) {
        size_t side = (size_t)1 << L;
        double *t = malloc(side * side * 4 * sizeof *t), w = ldexp(1.0, -L);
        if (!t) {
            tt_wtab_free(fn);
            return GN_ENOMEM;
        }
        for (size_t a = 0; a < side; a++)
            for (size_t b = 0; b < side; b++)
                wt_cell(fn, (double)a * w, (double)b * w, w, t + 4 * (a * side + b));
        fn->wt[L] = t;
    }
    fn->wt_lg = lg;
    return 0;
}

void tt_wtab_free(tt_fn *fn)
{
    for (int L = 0; L < 9; L++) {
        free(fn->wt[L]);
        fn->wt[L] = NULL;
    }
    fn->wt_lg = -1;
}

double tt_weight(const tt_fn *fn, const double *lo, double w)
{
    if (fn->rank == 3) {
        double s1 = 1 - 2 * TT_FTINY - 2 * lo[0], s2 = s1 - 2 * w;
        s1 = s1 < 0 ? 0 : s1 > 1 ? 1 : s1;
        s2 = s2 < 0 ? 0 : s2 > 1 ? 1 : s2;
        return (asin(s1) - asin(s2)) / (M_PI * w) * qinv_at(fn, lo[0] + w / 2, 0);
    }
    const double *ti = wt_at(fn, lo[0], lo[1], w), *to = wt_at(fn, lo[2], lo[3], w);
    if (ti && to) { /* the tabulated form of the lines below, the same arithmetic */
        if (!fn->recip)
            return ti[0];
        double a = 0.5 * (ti[0] + to[0]);
        double c = ti[1] * to[1] + ti[2] * to[2] + ti[3] * to[3];
        return a * (c >= cos(15 * M_PI / 180) ? 1 + 28 : 1);
    }
    double a = inv_cos_mean(lo[0], lo[1], w) * qinv_at(fn, lo[0] + w / 2, lo[1] + w / 2);
    if (!fn->recip)
        return a;
    a = 0.5 * (a + inv_cos_mean(lo[2], lo[3], w) * qinv_at(fn, lo[2] + w / 2, lo[3] + w / 2));
    return a * cap_factor(lo, w);
}

int tt_qinv_make(tt_fn *fn, int nq, int nout, double **qinv, size_t *evals)
{
    int R = fn->rank;
    size_t ncol = R == 3 ? (size_t)nq : (size_t)nq * (size_t)nq, nn = (size_t)nout * nout;
    double *q = malloc(ncol * sizeof *q), *x = malloc(nn * R * sizeof *x),
           *v = malloc(nn * sizeof *v);
    if (!q || !x || !v) {
        free(q);
        free(x);
        free(v);
        return GN_ENOMEM;
    }
    const tt_fn save = *fn;
    fn->qinv = NULL;
    double tot = 0;
    for (size_t c = 0; c < ncol; c++) {
        for (size_t b = 0; b < nn; b++) {
            double *p = x + b * R;
            if (R == 3) {
                p[0] = (c + 0.5) / (2.0 * nq);
            } else {
                p[0] = ((double)(c / (size_t)nq) + 0.5) / nq;
                p[1] = ((double)(c % (size_t)nq) + 0.5) / nq;
            }
            p[R - 2] = ((double)(b / (size_t)nout) + 0.5) / nout;
            p[R - 1] = ((double)(b % (size_t)nout) + 0.5) / nout;
        }
        tt_eval(fn, (int)nn, x, v, evals);
        double s = 0;
        for (size_t b = 0; b < nn; b++)
            s += v[b] * v[b];
        q[c] = s / (double)nn;
        tot += q[c];
    }
    /* relative to the mean column, floored so that an all-zero column stays finite */
    double mean = tot / (double)ncol;
    for (size_t c = 0; c < ncol; c++)
        q[c] = mean > 0 ? 1 / fmax(q[c] / mean, 1e-6) : 1;
    *fn = save;
    fn->qinv = q;
    fn->nq = nq;
    *qinv = q;
    free(x);
    free(v);
    return 0;
}

double tt_qtot_estimate(const tt_fn *fn, int lg, size_t *evals)
{
    int R = fn->rank;
    size_t side = (size_t)1 << lg;
    size_t n0 = R == 3 ? side / 2 : side; /* TT3: only the lower half of dimension 0 */
    size_t nout = side * side, ninc = R == 3 ? n0 : n0 * n0;
    double *x = malloc(nout * R * sizeof *x), *v = malloc(nout * sizeof *v);
    if (!x || !v) {
        free(x);
        free(v);
        return 0;
    }
    double w = 1.0 / (double)side, vol = pow(w, R), q = 0;
    for (size_t a = 0; a < ninc; a++) {
        double lo[4] = { 0, 0, 0, 0 };
        if (R == 3) {
            lo[0] = (double)a * w;
        } else {
            lo[0] = (double)(a / n0) * w;
            lo[1] = (double)(a % n0) * w;
        }
        for (size_t b = 0; b < nout; b++) {
            double *p = x + b * R;
            for (int d = 0; d < R - 2; d++)
                p[d] = lo[d] + 0.5 * w;
            p[R - 2] = ((double)(b / side) + 0.5) * w;
            p[R - 1] = ((double)(b % side) + 0.5) * w;
        }
        tt_eval(fn, (int)nout, x, v, evals);
        for (size_t b = 0; b < nout; b++) {
            double lo4[4] = { lo[0], lo[1], 0, 0 };
            if (R == 4) {
                lo4[2] = (double)(b / side) * w;
                lo4[3] = (double)(b % side) * w;
            }
            q += tt_weight(fn, lo4, w) * vol * v[b] * v[b];
        }
    }
    free(x);
    free(v);
    return q;
}
