/* polish.c — the last stage (notes §4): all identifiable parameters at once (θ and c),
 * bounded, in the LOG metric r = √w·(ln(1 + c·f) − ln(1 + c·y⁺)) (or a separable metric
 * with the projection's scales), with an optional Cauchy loss folded into the residual
 * (r̃ = sign(r)·√ρ(r²), which keeps the bridge a plain least-squares solve). The Jacobian
 * is analytic in c (the columns) and by central differences of the columns in θ; a
 * reflection row depends on αr only, a transmission row on αt and η only. The same
 * residuals give the final Jacobian for the standard errors. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

int gn_full_init(gn_full *f, const gn_design *g, const gn_fit_data *d, const size_t *idx,
                 size_t n, gn_fit_metric metric, double delta, double robust, int nthreads)
{
    memset(f, 0, sizeof *f);
    f->g = g;
    f->s = d->s;
    f->idx = idx;
    f->n = n;
    f->metric = metric;
    f->robust = robust;
    f->nthreads = nthreads;
    for (int k = 0; k < g->nth; k++)
        f->fp[f->np++] = g->th_fp[k];
    for (int j = 0; j < g->ncol; j++)
        f->fp[f->np++] = g->col_fp[j];
    if (metric != GN_FIT_LOG) {
        f->scale = malloc((n ? n : 1) * sizeof *f->scale);
        if (!f->scale)
            return GN_ENOMEM;
        for (size_t j = 0; j < n; j++)
            f->scale[j] = gn_metric_scale(metric, &d->s[idx[j]], delta, d->s[idx[j]].y);
    }
    return 0;
}

void gn_full_free(gn_full *f)
{
    free(f->scale);
    f->scale = NULL;
}

void gn_full_pack(const gn_full *f, const double p[GN_FP_N], double *x)
{
    for (int k = 0; k < f->np; k++)
        x[k] = p[f->fp[k]];
}

void gn_full_unpack(const gn_full *f, const double *x, double p[GN_FP_N])
{
    for (int k = 0; k < f->np; k++)
        p[f->fp[k]] = x[k];
}

typedef struct fpass {
    gn_full *f;
    double p[GN_FP_N];         /* all parameters */
    double c[GN_NNLS_MAX];     /* fitted linear coefficients, design order */
    gn_walter_nl nl;
    gn_walter_nl nlp[3], nlm[3]; /* perturbed θ, by design th index */
    double span[3];
    double *r, *jac;
    int bad;
} fpass;

static double dotc(const double *c, const double *col, int m)
{
    double v = 0;
    for (int j = 0; j < m; j++)
        v += c[j] * col[j];
    return v;
}

/* Residual of value fv at sample s/scale; *drdf its derivative. */
static double resid(const gn_full *f, const gn_fit_sample *s, double scale, double fv,
                    double *drdf)
{
    double r, d;
    if (f->metric == GN_FIT_LOG) {
        double c = fabs(s->i[2]), sw = sqrt(s->w);
        double u = gn_logt(c, fv) - gn_logt(c, s->y);
        double du = fv > 0 ? c / (1.0 + c * fv) : c;
        if (f->robust > 0) {
            double b2 = f->robust * f->robust, u2 = u * u;
            double rho = b2 * log1p(u2 / b2);
            double rt = sqrt(rho);
            double g = rt > 0 ? (u / (1.0 + u2 / b2)) / rt : 1.0;
            r = sw * (u < 0 ? -rt : rt);
            d = sw * g * du;
        } else {
            r = sw * u;
            d = sw * du;
        }
    } else {
        r = scale * (fv - s->y);
        d = scale;
    }
    *drdf = d;
    return r;
}

static void full_slice(void *ctx, int t, size_t b, size_t e)
{
    (void)t;
    fpass *P = ctx;
    gn_full *f = P->f;
    const gn_design *g = f->g;
    int m = g->ncol, nth = g->nth, np = f->np;
    for (size_t j = b; j < e; j++) {
        const gn_fit_sample *s = &f->s[f->idx[j]];
        double col[GN_NNLS_MAX];
        gn_design_cols(g, &P->nl, s->i, s->o, col);
        double fv = dotc(P->c, col, m), drdf;
        double r = resid(f, s, f->scale ? f->scale[j] : 0.0, fv, &drdf);
        if (!isfinite(r))
            P->bad = 1;
        P->r[j] = r;
        if (!P->jac)
            continue;
        double *J = &P->jac[j * (size_t)np];
        int refl = s->i[2] * s->o[2] > 0;
        for (int k = 0; k < nth; k++) {
            int fp = g->th_fp[k];
            if ((fp == GN_FP_ALPHA_R) != refl || !(P->span[k] > 0)) {
                J[k] = 0.0;
                continue;
            }
            double cp[GN_NNLS_MAX], cm[GN_NNLS_MAX];
            gn_design_cols(g, &P->nlp[k], s->i, s->o, cp);
            gn_design_cols(g, &P->nlm[k], s->i, s->o, cm);
            J[k] = drdf * (dotc(P->c, cp, m) - dotc(P->c, cm, m)) / P->span[k];
        }
        for (int q = 0; q < m; q++)
            J[nth + q] = drdf * col[q];
    }
}

static double fd_step(int fp, double v)
{
    return fp == GN_FP_ETA ? 1e-5 * fmax(v - 1.0, 1e-4) : 1e-5 * fmax(v, 1e-6);
}

int gn_full_eval(gn_full *f, const double *x, double *r, double *jac)
{
    const gn_design *g = f->g;
    fpass P;
    memset(&P, 0, sizeof P);
    P.f = f;
    memcpy(P.p, f->base, sizeof P.p);
    for (int k = 0; k < f->np; k++)
        if (!isfinite(x[k]))
            return -1;
    gn_full_unpack(f, x, P.p);
    for (int j = 0; j < g->ncol; j++)
        P.c[j] = P.p[g->col_fp[j]];
    double th[3], full[3];
    for (int k = 0; k < g->nth; k++)
        th[k] = P.p[g->th_fp[k]];
    gn_design_theta(g, th, full);
    gn_design_nl(g, full, &P.nl);
    if (jac) {
        for (int k = 0; k < g->nth; k++) {
            int fp = g->th_fp[k];
            double h = fd_step(fp, th[k]);
            double tp[3], tm[3], fu[3];
            memcpy(tp, th, sizeof th);
            memcpy(tm, th, sizeof th);
            tp[k] = fmin(th[k] + h, g->hi[fp]);
            tm[k] = fmax(th[k] - h, g->lo[fp]);
            P.span[k] = tp[k] - tm[k];
            gn_design_theta(g, tp, fu);
            gn_design_nl(g, fu, &P.nlp[k]);
            gn_design_theta(g, tm, fu);
            gn_design_nl(g, fu, &P.nlm[k]);
        }
    }
    P.r = r;
    P.jac = jac;
    gn_par_for(f->nthreads, f->n, full_slice, &P);
    return P.bad ? -1 : 0;
}

static int full_lsq(void *user, const double *x, double *r, double *jac)
{
    return gn_full_eval(user, x, r, jac);
}

int gn_full_solve(gn_full *f, double p[GN_FP_N], int max_iter, double ftol,
                  gn_lsq_summary *sum)
{
    const gn_design *g = f->g;
    double x[GN_FP_N], lo[GN_FP_N], hi[GN_FP_N];
    memcpy(f->base, p, sizeof f->base);
    gn_full_pack(f, p, x);
    for (int k = 0; k < f->np; k++) {
        int fp = f->fp[k];
        if (fp <= GN_FP_ETA) {
            lo[k] = g->lo[fp];
            hi[k] = g->hi[fp];
        } else {
            lo[k] = 0.0;
            hi[k] = HUGE_VAL;
        }
    }
    gn_lsq_problem pr = {f->np, (long)f->n, lo, hi, full_lsq, f};
    gn_lsq_opts o = {max_iter, ftol, 1e-12, ftol, 0};
    int rc = gn_lsq_solve(&pr, &o, x, sum);
    gn_full_unpack(f, x, p);
    return rc;
}

double gn_full_covariance(gn_full *f, const double p[GN_FP_N], double se[GN_FP_N],
                          double *corr_at_eta)
{
    for (int k = 0; k < GN_FP_N; k++)
        se[k] = NAN;
    if (corr_at_eta)
        *corr_at_eta = NAN;
    int np = f->np;
    double *J = malloc((f->n ? f->n : 1) * (size_t)np * sizeof *J);
    double *r = malloc((f->n ? f->n : 1) * sizeof *r);
    if (!J || !r) {
        free(J);
        free(r);
        return NAN;
    }
    double x[GN_FP_N];
    memcpy(f->base, p, sizeof f->base);
    gn_full_pack(f, p, x);
    double rc = NAN;
    if (gn_full_eval(f, x, r, J) == 0) {
        double A[GN_FP_N * GN_FP_N], E[GN_FP_N * GN_FP_N], d[GN_FP_N], ev[GN_FP_N];
        gn_jtj(J, f->n, np, A, d, f->nthreads);
        memcpy(E, A, sizeof A);
        gn_sym_eig(np, E, ev);
        rc = ev[np - 1] > 0 ? ev[0] / ev[np - 1] : 0.0;
        double ss = 0;
        for (size_t j = 0; j < f->n; j++)
            ss += r[j] * r[j];
        double dof = (double)f->n - np;
        double s2 = dof > 0 ? ss / dof : NAN;
        if (rc > 1e-13 && gn_spd_inverse(np, A) == 0) {
            for (int k = 0; k < np; k++)
                se[f->fp[k]] = d[k] * sqrt(fmax(0.0, s2 * A[k * np + k]));
            int ka = -1, ke = -1;
            for (int k = 0; k < np; k++) {
                if (f->fp[k] == GN_FP_ALPHA_T)
                    ka = k;
                if (f->fp[k] == GN_FP_ETA)
                    ke = k;
            }
            if (corr_at_eta && ka >= 0 && ke >= 0)
                *corr_at_eta = A[ka * np + ke] / sqrt(A[ka * np + ka] * A[ke * np + ke]);
        }
    }
    free(J);
    free(r);
    return rc;
}
