/* walter.c — the Walter fit's driver (DESIGN.md §7, notes §4): decide whether the data can
 * determine f0r, build the variant's design, run the stages — grid and K distinct starts
 * of the projected problem on a subsample, refinement of the best on all training samples,
 * the log polish of every identifiable parameter, the covariance of the final Jacobian —
 * and turn the identifiable parameters back into the paper's (ηi = 1, f0t by the stated
 * rule), with errors, energy and flags. AUTO fits the three variants and keeps the one with
 * the lowest held-out log-RMS. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

void gn_fit_opts_default(gn_fit_opts *o)
{
    memset(o, 0, sizeof *o);
    o->variant = GN_FIT_PHYSICAL;
    o->metric = GN_FIT_LOG;
    o->nstarts = 4;
    o->polish = 1;
    o->robust_scale = 0;
    o->kdt = -1;
    o->f0r_fixed = 0.04;
    o->alpha_min = 1e-4;
    o->alpha_max = 1.0;
    o->eta_min = 1.0 + 1e-3;
    o->eta_max = 3.0;
    o->resolution_deg = 0.0573;
    o->subsample = 40000;
    o->max_iter = 100;
    o->nthreads = gn_par_cpus();
}

static const char *const param_names[GN_FP_N] = {"alpha_r", "alpha_t", "eta", "kd",
                                                 "a",       "b",       "t",   "kdt"};

const char *gn_fit_param_name(int k)
{
    return k >= 0 && k < GN_FP_N ? param_names[k] : "?";
}

static const char *const variant_names[] = {"physical", "cal", "thin", "auto"};

int gn_fit_variant_from_name(const char *name, gn_fit_variant *v, gn_err *e)
{
    for (int k = 0; k < 4; k++)
        if (strcmp(name, variant_names[k]) == 0) {
            *v = (gn_fit_variant)k;
            return 0;
        }
    return gn_err_set(e, GN_EINVAL, "unknown variant '%s' (physical, cal, thin, auto)", name);
}

const char *gn_fit_variant_name(gn_fit_variant v)
{
    return v >= 0 && v <= GN_FIT_AUTO ? variant_names[v] : "?";
}

static const char *const metric_names[] = {"cosl2", "log", "rel"};

int gn_fit_metric_from_name(const char *name, gn_fit_metric *m, gn_err *e)
{
    for (int k = 0; k < 3; k++)
        if (strcmp(name, metric_names[k]) == 0) {
            *m = (gn_fit_metric)k;
            return 0;
        }
    return gn_err_set(e, GN_EINVAL, "unknown metric '%s' (cosl2, log, rel)", name);
}

const char *gn_fit_metric_name(gn_fit_metric m)
{
    return m >= 0 && m <= GN_FIT_REL ? metric_names[m] : "?";
}

void gn_fit_result_free(gn_fit_result *r)
{
    if (!r)
        return;
    free(r->energy);
    r->energy = NULL;
    r->nenergy = 0;
}

static void progress(const gn_fit_opts *o, const char *stage, double f)
{
    if (o->progress)
        o->progress(o->progress_ctx, stage, f);
}

/* The paper's parameters and the evaluable model from the identifiable ones. */
static void to_model(gn_fit_result *r, const gn_design *g)
{
    const double *p = r->p;
    double th[3], full[3], c[GN_NNLS_MAX], coef[GN_WALTER_NCOL];
    for (int k = 0; k < g->nth; k++)
        th[k] = p[g->th_fp[k]];
    gn_design_theta(g, th, full);
    for (int j = 0; j < g->ncol; j++)
        c[j] = p[g->col_fp[j]];
    gn_design_coef(g, c, coef);
    gn_design_nl(g, full, &r->model.nl);
    memcpy(r->model.c, coef, sizeof coef);

    gn_walter_params *q = &r->params;
    memset(q, 0, sizeof *q);
    q->model = g->variant == GN_FIT_CAL    ? GN_MODEL_WALTER_CAL
               : g->variant == GN_FIT_THIN ? GN_MODEL_THIN
                                           : GN_MODEL_WALTER;
    q->kd = coef[GN_COL_KD];
    q->ksr = coef[GN_COL_RA] + coef[GN_COL_RB];
    q->f0r = g->f0r_fixed ? g->f0r : q->ksr > 0 ? coef[GN_COL_RA] / q->ksr : g->f0r;
    q->alpha_r = q->alpha_rx = q->alpha_ry = full[0];
    q->alpha_t = full[1];
    q->eta_i = 1.0;
    q->eta_o = g->tlobe == GN_TLOBE_THIN ? 1.5 : full[2];
    double f0t = (q->eta_o - 1.0) / (q->eta_o + 1.0);
    q->f0t = f0t * f0t;
    q->kst = coef[GN_COL_T] / (1.0 - q->f0t);
    q->kdt = coef[GN_COL_KDT];
}

/* Index list of the training samples, and a hashed subsample of at most max of them. */
static int make_index(const gn_fit_data *d, size_t max, size_t **train, size_t *ntrain,
                      size_t **sub, size_t *nsub)
{
    *train = malloc((d->n ? d->n : 1) * sizeof **train);
    if (!*train)
        return GN_ENOMEM;
    size_t n = 0;
    for (size_t j = 0; j < d->n; j++)
        if (!d->s[j].held)
            (*train)[n++] = j;
    *ntrain = n;
    if (max == 0 || n <= max) {
        *sub = *train;
        *nsub = n;
        return 0;
    }
    *sub = malloc(max * 2 * sizeof **sub);
    if (!*sub)
        return GN_ENOMEM;
    double p = (double)max / (double)n;
    size_t m = 0;
    for (size_t k = 0; k < n && m < 2 * max; k++)
        if (gn_hash_u01((*train)[k], 0x5eed) < p)
            (*sub)[m++] = (*train)[k];
    *nsub = m;
    return 0;
}

/* One variant on the given index lists; fills r (energy not yet). */
static int fit_variant(const gn_fit_data *d, const gn_fit_opts *o, gn_fit_variant v, int f0r_fixed,
                       const size_t *train, size_t ntrain, const size_t *sub, size_t nsub,
                       double delta, gn_fit_result *r, gn_design *g, gn_err *e)
{
    double t0 = gn_fit_now();
    gn_design_init(g, v, d, o, f0r_fixed);
    if (g->ncol == 0)
        return gn_err_set(e, GN_EINVAL, "fit: no samples to fit");
    r->variant = v;
    r->metric = o->metric;
    r->f0r_fixed = f0r_fixed;
    memcpy(r->lo, g->lo, sizeof r->lo);
    memcpy(r->hi, g->hi, sizeof r->hi);
    r->n_train = ntrain;
    r->n_fit_stage = nsub;

    gn_vp vp;
    if (gn_vp_init(&vp, g, d, sub, nsub, o->metric, delta, o->nthreads))
        return gn_err_set(e, GN_ENOMEM, "fit: out of memory (%zu samples)", nsub);
    int kmax = o->nstarts < 4 ? 4 : o->nstarts > GN_FIT_MAX_STARTS ? GN_FIT_MAX_STARTS
                                                                  : o->nstarts;
    double starts[GN_FIT_MAX_STARTS][3];
    progress(o, "grid", 0);
    int ns = gn_grid_starts(&vp, o, starts, kmax);
    double t1 = gn_fit_now();
    r->seconds_grid = t1 - t0;
    int best = -1;
    double th[GN_FIT_MAX_STARTS][3];
    for (int k = 0; k < ns; k++) {
        progress(o, "starts", (double)k / ns);
        memcpy(th[k], starts[k], sizeof th[k]);
        gn_lsq_summary sum;
        gn_vp_solve(&vp, th[k], o->max_iter, 1e-10, &sum);
        gn_fit_start *st = &r->starts[k];
        memset(st, 0, sizeof *st);
        gn_design_theta(g, starts[k], st->theta0);
        gn_design_theta(g, th[k], st->theta);
        st->cost = gn_vp_eval(&vp, th[k], NULL, NULL);
        st->iterations = sum.iterations;
        st->converged = sum.converged;
        if (best < 0 || st->cost < r->starts[best].cost)
            best = k;
    }
    r->nstarts = ns;
    gn_vp_free(&vp);
    double t2 = gn_fit_now();
    r->seconds_starts = t2 - t1;

    /* refine the best start on every training sample */
    double x[3] = {0};
    if (best >= 0)
        memcpy(x, th[best], sizeof x);
    if (gn_vp_init(&vp, g, d, train, ntrain, o->metric, delta, o->nthreads))
        return gn_err_set(e, GN_ENOMEM, "fit: out of memory (%zu samples)", ntrain);
    if (sub != train) {
        progress(o, "refine", 0);
        gn_lsq_summary sum;
        gn_vp_solve(&vp, x, o->max_iter < 30 ? o->max_iter : 30, 1e-8, &sum);
        r->iter_refine = sum.iterations;
    }
    double c[GN_NNLS_MAX];
    gn_vp_eval(&vp, x, c, NULL);
    gn_vp_free(&vp);
    double t3 = gn_fit_now();
    r->seconds_refine = t3 - t2;

    for (int k = 0; k < GN_FP_N; k++) {
        r->p[k] = 0;
        r->active[k] = 0;
    }
    double full[3];
    gn_design_theta(g, x, full);
    r->p[GN_FP_ALPHA_R] = full[0];
    r->p[GN_FP_ALPHA_T] = full[1];
    r->p[GN_FP_ETA] = full[2];
    for (int k = 0; k < g->nth; k++)
        r->active[g->th_fp[k]] = 1;
    for (int j = 0; j < g->ncol; j++) {
        r->p[g->col_fp[j]] = c[j];
        r->active[g->col_fp[j]] = 1;
    }

    /* polish all identifiable parameters in the log metric; final Jacobian */
    gn_fit_metric fm = o->polish ? GN_FIT_LOG : o->metric;
    gn_full fu;
    if (gn_full_init(&fu, g, d, train, ntrain, fm, delta, o->polish ? o->robust_scale : 0,
                     o->nthreads))
        return gn_err_set(e, GN_ENOMEM, "fit: out of memory (polish)");
    if (o->polish) {
        progress(o, "polish", 0);
        gn_lsq_summary sum;
        double keep[GN_FP_N];
        memcpy(keep, r->p, sizeof keep);
        int pr = gn_full_solve(&fu, r->p, o->max_iter < 50 ? o->max_iter : 50, 1e-8, &sum);
        r->iter_polish = sum.iterations;
        if (pr != 0)
            memcpy(r->p, keep, sizeof keep);
    }
    double t4 = gn_fit_now();
    r->seconds_polish = t4 - t3;
    progress(o, "covariance", 0);
    r->rcond = gn_full_covariance(&fu, r->p, r->se, &r->corr_alphat_eta);
    gn_full_free(&fu);
    to_model(r, g);
    r->train = gn_fit_errors_of(d, &r->model, 0);
    r->held = gn_fit_errors_of(d, &r->model, 1);
    return 0;
}

/* Per-group energy of the fitted model. */
static int energy(gn_fit_result *r, const gn_fit_data *d)
{
    r->energy = calloc(d->ngroups ? d->ngroups : 1, sizeof *r->energy);
    if (!r->energy)
        return GN_ENOMEM;
    r->nenergy = d->ngroups;
    for (size_t g = 0; g < d->ngroups; g++) {
        gn_fit_energy *en = &r->energy[g];
        en->theta_i = d->groups[g].theta_i;
        en->phi_i = d->groups[g].phi_i;
        en->hemisphere = d->groups[g].hemisphere;
        double i[3], R = NAN, T = NAN;
        gn_dir_from_pab(en->theta_i, en->phi_i, i);
        if (gn_walter_albedo(&r->model, i, 64, &R, &T) == 0)
            en->model = en->hemisphere == 'r' ? R : T;
        else
            en->model = NAN;
    }
    for (size_t j = 0; j < d->n; j++) {
        const gn_fit_sample *x = &d->s[j];
        gn_fit_energy *en = &r->energy[x->group];
        double co = fabs(x->o[2]);
        en->measured += x->w * x->y * co;
        en->model_at_samples += x->w * gn_walter_value(&r->model, x->i, x->o) * co;
    }
    return 0;
}

int gn_fit_walter(const gn_fit_data *d, const gn_fit_opts *oin, gn_fit_result *r, gn_err *e)
{
    double t0 = gn_fit_now();
    memset(r, 0, sizeof *r);
    gn_fit_opts o;
    if (oin)
        o = *oin;
    else
        gn_fit_opts_default(&o);
    if (o.nthreads < 1)
        o.nthreads = 1;
    if (!(o.alpha_min >= 1e-4 && o.alpha_max > o.alpha_min && o.eta_min >= 1.0 + 1e-4 &&
          o.eta_max > o.eta_min))
        return gn_err_set(e, GN_EINVAL, "fit: bounds need 1e-4 ≤ alpha_min < alpha_max and "
                          "1 + 1e-4 ≤ eta_min < eta_max");
    size_t *train = NULL, *sub = NULL, ntrain = 0, nsub = 0;
    if (make_index(d, o.subsample, &train, &ntrain, &sub, &nsub)) {
        free(train);
        return gn_err_set(e, GN_ENOMEM, "fit: out of memory");
    }
    if (ntrain < 16) {
        if (sub != train)
            free(sub);
        free(train);
        return gn_err_set(e, GN_EINVAL, "fit: %zu training samples: too few", ntrain);
    }
    double delta = gn_metric_delta(d);
    int f0r_fixed = !gn_design_has_grazing(d);
    gn_design g;
    int rc = 0;
    for (int k = 0; k < 3; k++)
        r->variant_log_rms[k] = NAN;
    if (o.variant != GN_FIT_AUTO) {
        rc = fit_variant(d, &o, o.variant, f0r_fixed, train, ntrain, sub, nsub, delta, r, &g, e);
    } else {
        gn_fit_result best;
        gn_design gbest;
        int have = 0;
        for (int v = 0; v < 3 && !rc; v++) {
            gn_fit_result cur;
            gn_design gc;
            memset(&cur, 0, sizeof cur);
            rc = fit_variant(d, &o, (gn_fit_variant)v, f0r_fixed, train, ntrain, sub, nsub, delta,
                             &cur, &gc, e);
            if (rc)
                break;
            double score = cur.held.n ? cur.held.log_rms : cur.train.log_rms;
            r->variant_log_rms[v] = score;
            double bscore = have ? (best.held.n ? best.held.log_rms : best.train.log_rms) : 0;
            if (!have || score < bscore) {
                best = cur;
                gbest = gc;
                have = 1;
            }
        }
        if (!rc) {
            double vl[3];
            memcpy(vl, r->variant_log_rms, sizeof vl);
            *r = best;
            memcpy(r->variant_log_rms, vl, sizeof vl);
            g = gbest;
        }
    }
    if (sub != train)
        free(sub);
    free(train);
    if (rc)
        return rc;
    if (energy(r, d)) {
        gn_fit_result_free(r);
        return gn_err_set(e, GN_ENOMEM, "fit: out of memory");
    }
    gn_flags_eval(r, &g, d, &o);
    r->seconds = gn_fit_now() - t0;
    r->peak_rss_kb = gn_fit_peak_rss_kb();
    progress(&o, "done", 1);
    return 0;
}
