/* naive.c — the paper's literal 9-parameter problem (kd, ksr, f0r, αr, kst, f0t, αt, ηi,
 * ηo), kept as the reference the reduced fit is measured against (issue §4, §5; notes §1):
 * one bounded trust-region solve in the COSL2 metric with central-difference derivatives
 * (re-evaluating the basis only for the parameters that enter it nonlinearly, and only on
 * the side a parameter acts on). Its JᵀJ is singular along ηi·s, ηo·s and along f0t at
 * fixed kst·(1−f0t); gn_fit_rcond_at measures that against the reduced problem. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

enum { NV = 9 };

typedef struct naive {
    const gn_fit_sample *s;
    const size_t *idx;
    size_t n;
    int nthreads;
    double lo[NV], hi[NV];
} naive;

typedef struct npass {
    const naive *nv;
    const double *x;
    double *r, *jac;
    int bad;
} npass;

/* Basis coefficients and nl from the nine parameters. */
static int split(const double *x, double c[GN_WALTER_NCOL], gn_walter_nl *nl)
{
    c[GN_COL_KD] = x[0];
    c[GN_COL_RA] = x[1] * x[2];
    c[GN_COL_RB] = x[1] * (1.0 - x[2]);
    c[GN_COL_T] = x[4] * (1.0 - x[5]);
    c[GN_COL_KDT] = 0.0;
    nl->tlobe = GN_TLOBE_WALTER;
    nl->alpha_rx = nl->alpha_ry = x[3];
    nl->alpha_t = x[6];
    nl->eta = x[8] / x[7];
    return fabs(nl->eta - 1.0) >= 1e-7 ? 0 : -1;
}

static double value(const double *x, const double i[3], const double o[3])
{
    double c[GN_WALTER_NCOL], b[GN_WALTER_NCOL];
    gn_walter_nl nl;
    if (split(x, c, &nl))
        return 0.0;
    gn_walter_basis(&nl, i, o, b);
    return gn_walter_dot(c, b);
}

static void naive_slice(void *ctx, int t, size_t b, size_t e)
{
    (void)t;
    npass *P = ctx;
    const naive *nv = P->nv;
    double c[GN_WALTER_NCOL];
    gn_walter_nl nl;
    split(P->x, c, &nl);
    for (size_t j = b; j < e; j++) {
        const gn_fit_sample *s = &nv->s[nv->idx[j]];
        double sc = sqrt(s->w) * fabs(s->i[2]);
        double bas[GN_WALTER_NCOL];
        gn_walter_basis(&nl, s->i, s->o, bas);
        double f = gn_walter_dot(c, bas);
        P->r[j] = sc * (f - s->y);
        if (!isfinite(P->r[j]))
            P->bad = 1;
        if (!P->jac)
            continue;
        double *J = &P->jac[j * NV];
        int refl = s->i[2] * s->o[2] > 0;
        for (int k = 0; k < NV; k++) {
            int acts = (k <= 3) == refl; /* 0..3 reflection, 4..8 transmission */
            if (!acts) {
                J[k] = 0.0;
                continue;
            }
            double xp[NV], xm[NV];
            memcpy(xp, P->x, sizeof xp);
            memcpy(xm, P->x, sizeof xm);
            double h = 1e-6 * fmax(fabs(P->x[k]), 1e-3);
            xp[k] = fmin(P->x[k] + h, nv->hi[k]);
            xm[k] = fmax(P->x[k] - h, nv->lo[k]);
            double span = xp[k] - xm[k];
            double fp, fm;
            if (k == 3 || k >= 6) { /* enters the basis */
                fp = value(xp, s->i, s->o);
                fm = value(xm, s->i, s->o);
            } else {
                double cc[GN_WALTER_NCOL];
                gn_walter_nl q;
                split(xp, cc, &q);
                fp = gn_walter_dot(cc, bas);
                split(xm, cc, &q);
                fm = gn_walter_dot(cc, bas);
            }
            J[k] = span > 0 ? sc * (fp - fm) / span : 0.0;
        }
    }
}

static int naive_eval(void *user, const double *x, double *r, double *jac)
{
    naive *nv = user;
    for (int k = 0; k < NV; k++)
        if (!isfinite(x[k]))
            return -1;
    npass P = {nv, x, r, jac, 0};
    gn_par_for(nv->nthreads, nv->n, naive_slice, &P);
    return P.bad ? -1 : 0;
}

static void pack(const gn_walter_params *p, double *x)
{
    double v[NV] = {p->kd, p->ksr, p->f0r, p->alpha_r, p->kst, p->f0t, p->alpha_t, p->eta_i,
                    p->eta_o};
    memcpy(x, v, sizeof v);
}

static void unpack(const double *x, gn_walter_params *p)
{
    p->model = GN_MODEL_WALTER;
    p->kd = x[0], p->ksr = x[1], p->f0r = x[2], p->alpha_r = x[3];
    p->alpha_rx = p->alpha_ry = x[3];
    p->kst = x[4], p->f0t = x[5], p->alpha_t = x[6], p->eta_i = x[7], p->eta_o = x[8];
    p->kdt = 0;
}

static int naive_init(naive *nv, const gn_fit_data *d, int nthreads)
{
    memset(nv, 0, sizeof *nv);
    size_t *idx = malloc((d->n ? d->n : 1) * sizeof *idx);
    if (!idx)
        return GN_ENOMEM;
    size_t n = 0;
    for (size_t j = 0; j < d->n; j++)
        if (!d->s[j].held)
            idx[n++] = j;
    nv->s = d->s;
    nv->idx = idx;
    nv->n = n;
    nv->nthreads = nthreads;
    const double lo[NV] = {0, 0, 0, 1e-4, 0, 0, 1e-4, 1.0, 1.0};
    const double hi[NV] = {1, HUGE_VAL, 1, 1, HUGE_VAL, 0.99, 1, 3.0, 3.0};
    memcpy(nv->lo, lo, sizeof lo);
    memcpy(nv->hi, hi, sizeof hi);
    return 0;
}

/* Reciprocal condition of the column-scaled JᵀJ of the naive problem at x. */
static double naive_rcond(naive *nv, const double *x)
{
    double *J = malloc((nv->n ? nv->n : 1) * NV * sizeof *J);
    double *r = malloc((nv->n ? nv->n : 1) * sizeof *r);
    double rc = NAN;
    if (J && r && naive_eval(nv, x, r, J) == 0) {
        double A[NV * NV], dd[NV], ev[NV];
        gn_jtj(J, nv->n, NV, A, dd, nv->nthreads);
        gn_sym_eig(NV, A, ev);
        rc = ev[NV - 1] > 0 ? fmax(0.0, ev[0]) / ev[NV - 1] : 0.0;
    }
    free(J);
    free(r);
    return rc;
}

int gn_fit_naive(const gn_fit_data *d, gn_walter_params *p, int max_iter, int nthreads,
                 gn_fit_naive_result *res, gn_err *e)
{
    memset(res, 0, sizeof *res);
    naive nv;
    if (naive_init(&nv, d, nthreads < 1 ? 1 : nthreads))
        return gn_err_set(e, GN_ENOMEM, "fit: out of memory (naive)");
    double x[NV];
    pack(p, x);
    gn_lsq_problem pr = {NV, (long)nv.n, nv.lo, nv.hi, naive_eval, &nv};
    gn_lsq_opts o = {max_iter > 0 ? max_iter : 100, 1e-10, 1e-12, 1e-10, 0};
    gn_lsq_summary sum;
    double t0 = gn_fit_now();
    gn_lsq_solve(&pr, &o, x, &sum);
    res->seconds = gn_fit_now() - t0;
    res->cost = sum.final_cost;
    res->iterations = sum.iterations;
    res->converged = sum.converged;
    unpack(x, p);
    res->rcond = naive_rcond(&nv, x);
    free((void *)nv.idx);
    return 0;
}

double gn_fit_rcond_at(const gn_fit_data *d, const gn_walter_params *p, int naive_problem)
{
    if (naive_problem) {
        naive nv;
        if (naive_init(&nv, d, gn_par_cpus()))
            return NAN;
        double x[NV];
        pack(p, x);
        double rc = naive_rcond(&nv, x);
        free((void *)nv.idx);
        return rc;
    }
    gn_fit_opts o;
    gn_fit_opts_default(&o);
    o.kdt = 0;
    gn_fit_variant v = p->model == GN_MODEL_WALTER_CAL ? GN_FIT_CAL
                       : p->model == GN_MODEL_THIN     ? GN_FIT_THIN
                                                       : GN_FIT_PHYSICAL;
    gn_design g;
    gn_design_init(&g, v, d, &o, 0);
    size_t *idx = malloc((d->n ? d->n : 1) * sizeof *idx);
    if (!idx)
        return NAN;
    size_t n = 0;
    for (size_t j = 0; j < d->n; j++)
        if (!d->s[j].held)
            idx[n++] = j;
    gn_full f;
    double rc = NAN;
    if (gn_full_init(&f, &g, d, idx, n, GN_FIT_COSL2, 1.0, 0, gn_par_cpus()) == 0) {
        double q[GN_FP_N] = {0}, se[GN_FP_N];
        q[GN_FP_ALPHA_R] = p->alpha_r;
        q[GN_FP_ALPHA_T] = p->alpha_t;
        q[GN_FP_ETA] = p->eta_o / p->eta_i;
        q[GN_FP_KD] = p->kd;
        q[GN_FP_A] = p->ksr * p->f0r;
        q[GN_FP_B] = p->ksr * (1.0 - p->f0r);
        q[GN_FP_T] = p->kst * (1.0 - p->f0t);
        rc = gn_full_covariance(&f, q, se, NULL);
    }
    gn_full_free(&f);
    free(idx);
    return rc;
}
