/* project.c — the projected (variable projection) cost of notes §4/§6: for the nonlinear
 * θ only, evaluate the columns Φ(θ) at every sample, form the weighted Gram ΦᵀS²Φ and
 * ΦᵀS²y, solve the exact NNLS for c ≥ 0 and return r = S(Φc − y). Ceres then works on
 * θ (≤ 3 parameters) with a Jacobian by central differences of this r (bounded steps, one-
 * sided at a bound; the NNLS's kinks are harmless). A perturbation of αr only changes the
 * reflection rows (the Gram is block diagonal between the sides), so only those columns are
 * re-evaluated. Column evaluation and Gram accumulation run in parallel slices. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

enum { SIDE_R = 1, SIDE_T = 2 };

int gn_vp_init(gn_vp *vp, const gn_design *g, const gn_fit_data *d, const size_t *idx, size_t n,
               gn_fit_metric metric, double delta, int nthreads)
{
    memset(vp, 0, sizeof *vp);
    vp->g = g;
    vp->s = d->s;
    vp->idx = idx;
    vp->n = n;
    vp->nthreads = nthreads;
    size_t n1 = n ? n : 1;
    vp->scale = malloc(n1 * sizeof(double));
    vp->cols = malloc(n1 * (size_t)g->ncol * sizeof(double));
    vp->side = malloc(n1);
    vp->tmp = malloc(n1 * (size_t)g->ncol * sizeof(double));
    vp->rp = malloc(n1 * sizeof(double));
    vp->rm = malloc(n1 * sizeof(double));
    if (!vp->scale || !vp->cols || !vp->side || !vp->tmp || !vp->rp || !vp->rm) {
        gn_vp_free(vp);
        return GN_ENOMEM;
    }
    for (size_t j = 0; j < n; j++) {
        const gn_fit_sample *s = &d->s[idx[j]];
        vp->scale[j] = gn_metric_scale(metric, s, delta, gn_metric_ylin(d->s, s));
        vp->side[j] = s->i[2] * s->o[2] > 0 ? SIDE_R : SIDE_T;
    }
    return 0;
}

void gn_vp_free(gn_vp *vp)
{
    free(vp->side);
    free(vp->tmp);
    free(vp->rp);
    free(vp->rm);
    free(vp->scale);
    free(vp->cols);
    memset(vp, 0, sizeof *vp);
}

typedef struct pass {
    gn_vp *vp;
    gn_walter_nl nl;
    unsigned mask;        /* sides whose columns are recomputed */
    const double *base;   /* columns for the other sides */
    double *out;          /* columns written */
    double G[8][GN_NNLS_MAX * GN_NNLS_MAX], b[8][GN_NNLS_MAX], yy[8];
    const double *c;      /* residual pass: coefficients */
    double *r;
} pass;

static void cols_slice(void *ctx, int t, size_t b, size_t e)
{
    pass *p = ctx;
    gn_vp *vp = p->vp;
    int m = vp->g->ncol;
    const unsigned char *side = vp->side;
    double G[GN_NNLS_MAX * GN_NNLS_MAX] = {0}, bb[GN_NNLS_MAX] = {0}, yy = 0;
    for (size_t j = b; j < e; j++) {
        const gn_fit_sample *s = &vp->s[vp->idx[j]];
        double *col = &p->out[j * (size_t)m];
        if (side[j] & p->mask)
            gn_design_cols(vp->g, &p->nl, s->i, s->o, col);
        else if (p->base != p->out)
            memcpy(col, &p->base[j * (size_t)m], (size_t)m * sizeof(double));
        double sc = vp->scale[j], s2 = sc * sc;
        for (int r = 0; r < m; r++) {
            if (col[r] == 0.0)
                continue;
            double v = s2 * col[r];
            bb[r] += v * s->y;
            for (int q = 0; q <= r; q++)
                G[r * m + q] += v * col[q];
        }
        yy += s2 * s->y * s->y;
    }
    for (int k = 0; k < m * m; k++)
        p->G[t][k] += G[k];
    for (int k = 0; k < m; k++)
        p->b[t][k] += bb[k];
    p->yy[t] += yy;
}

static void resid_slice(void *ctx, int t, size_t b, size_t e)
{
    (void)t;
    pass *p = ctx;
    gn_vp *vp = p->vp;
    int m = vp->g->ncol;
    for (size_t j = b; j < e; j++) {
        const double *col = &p->out[j * (size_t)m];
        double f = 0.0;
        for (int q = 0; q < m; q++)
            f += p->c[q] * col[q];
        p->r[j] = vp->scale[j] * (f - vp->s[vp->idx[j]].y);
    }
}

static int nthreads_used(const gn_vp *vp)
{
    int t = vp->nthreads < 1 ? 1 : vp->nthreads > 8 ? 8 : vp->nthreads;
    return vp->n < 2048 ? 1 : t;
}

/* Columns at th (sides in mask recomputed, others from base) into out, NNLS into c,
 * residuals into r (may be NULL). Returns ½‖r‖². */
static double eval_at(gn_vp *vp, const double *th, unsigned mask, const double *base, double *out,
                      double *c, double *r)
{
    pass p;
    memset(&p, 0, sizeof p);
    p.vp = vp;
    double full[3];
    gn_design_theta(vp->g, th, full);
    gn_design_nl(vp->g, full, &p.nl);
    p.mask = mask;
    p.base = base;
    p.out = out;
    int nt = nthreads_used(vp);
    gn_par_for(nt, vp->n, cols_slice, &p);
    int m = vp->g->ncol;
    double G[GN_NNLS_MAX * GN_NNLS_MAX] = {0}, b[GN_NNLS_MAX] = {0}, yy = 0;
    for (int t = 0; t < nt; t++) {
        for (int k = 0; k < m * m; k++)
            G[k] += p.G[t][k];
        for (int k = 0; k < m; k++)
            b[k] += p.b[t][k];
        yy += p.yy[t];
    }
    for (int rr = 0; rr < m; rr++)
        for (int q = rr + 1; q < m; q++)
            G[rr * m + q] = G[q * m + rr];
    double cc[GN_NNLS_MAX];
    double obj = gn_nnls(m, G, b, cc);
    if (c)
        memcpy(c, cc, (size_t)m * sizeof(double));
    vp->evals++;
    if (!r)
        return fmax(0.0, 0.5 * yy + obj);
    p.c = cc;
    p.r = r;
    gn_par_for(nt, vp->n, resid_slice, &p);
    double cost = 0;
    for (size_t j = 0; j < vp->n; j++)
        cost += r[j] * r[j];
    return 0.5 * cost;
}

double gn_vp_eval(gn_vp *vp, const double *th, double *c, double *r)
{
    return eval_at(vp, th, SIDE_R | SIDE_T, vp->cols, vp->cols, c, r);
}

double gn_vp_eval_sides(gn_vp *vp, const double *th, unsigned sides)
{
    return eval_at(vp, th, sides, vp->cols, vp->cols, NULL, NULL);
}

/* Step for central differences of parameter fp at v inside [lo, hi]. */
static double fd_step(int fp, double v)
{
    return fp == GN_FP_ETA ? 1e-5 * fmax(v - 1.0, 1e-4) : 1e-5 * fmax(v, 1e-6);
}

static int vp_lsq(void *user, const double *x, double *r, double *jac)
{
    gn_vp *vp = user;
    const gn_design *g = vp->g;
    for (int k = 0; k < g->nth; k++)
        if (!isfinite(x[k]))
            return -1;
    eval_at(vp, x, SIDE_R | SIDE_T, vp->cols, vp->cols, NULL, r);
    if (!jac)
        return 0;
    int nth = g->nth;
    for (int k = 0; k < nth; k++) {
        int fp = g->th_fp[k];
        double lo = g->lo[fp], hi = g->hi[fp];
        double h = fd_step(fp, x[k]);
        double xp[3], xm[3];
        memcpy(xp, x, (size_t)nth * sizeof *x);
        memcpy(xm, x, (size_t)nth * sizeof *x);
        xp[k] = fmin(x[k] + h, hi);
        xm[k] = fmax(x[k] - h, lo);
        double span = xp[k] - xm[k];
        unsigned mask = fp == GN_FP_ALPHA_R ? SIDE_R : SIDE_T;
        const double *rp = r, *rm = r;
        if (xp[k] != x[k]) {
            eval_at(vp, xp, mask, vp->cols, vp->tmp, NULL, vp->rp);
            rp = vp->rp;
        }
        if (xm[k] != x[k]) {
            eval_at(vp, xm, mask, vp->cols, vp->tmp, NULL, vp->rm);
            rm = vp->rm;
        }
        if (!(span > 0)) {
            for (size_t j = 0; j < vp->n; j++)
                jac[j * (size_t)nth + k] = 0.0;
            continue;
        }
        for (size_t j = 0; j < vp->n; j++)
            jac[j * (size_t)nth + k] = (rp[j] - rm[j]) / span;
    }
    return 0;
}

int gn_vp_solve(gn_vp *vp, double *th, int max_iter, double ftol, gn_lsq_summary *sum)
{
    const gn_design *g = vp->g;
    double lo[3], hi[3];
    for (int k = 0; k < g->nth; k++) {
        lo[k] = g->lo[g->th_fp[k]];
        hi[k] = g->hi[g->th_fp[k]];
    }
    gn_lsq_problem p = {g->nth, (long)vp->n, lo, hi, vp_lsq, vp};
    gn_lsq_opts o = {max_iter, ftol, 1e-12, ftol, 0};
    return gn_lsq_solve(&p, &o, th, sum);
}
