/* tradeoff.c — error against run time. (1) The Walter fit re-run on the run's samples (the
 * stages' 10 % held-out split) with smaller and larger budgets — iterations per solve,
 * multistart starts, the log polish on or off — its held-out errors over its wall time,
 * with the stage's own fit marked. (2) Tensor trees of the reflection (rf) component of
 * the interpolant (as the ttree stage tabulates it: RADIANCE frame, isotropic data through
 * the slice cache) for several depths and merge tolerances: held-out error against the
 * measured samples and text size, over build time. Two PNGs. */
#include "internal.h"

#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Point labels, leaving out any that would overlap one already drawn. */
static void labels(cairo_t *cr, const rp_axes *a, const double *x, const double *y,
                   char (*lab)[32], int n)
{
    double px[16], py[16];
    int m = 0;
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    for (int k = 0; k < n && m < 16; k++) {
        if (!(isfinite(y[k]) && y[k] > 0 && x[k] > 0))
            continue;
        double X = rp_px(a, x[k]) + 6, Y = rp_py(a, y[k]) - 8;
        int clash = 0;
        for (int j = 0; j < m && !clash; j++)
            clash = fabs(px[j] - X) < 50 && fabs(py[j] - Y) < 11;
        if (clash)
            continue;
        rp_text(cr, X, Y, lab[k], 9, 0, 0);
        px[m] = X, py[m++] = Y;
    }
}

typedef struct budget {
    int nstarts, max_iter, polish;
} budget;

static const budget full_budgets[] = {{4, 1, 0}, {4, 3, 0}, {4, 10, 0}, {4, 100, 1}, {8, 100, 1}};

#define FIT_TRAIN_MAX 20000 /* training samples of the re-runs (a regular subsample) */

/* d with every k-th training sample (weights × k, no neighbours) and every held-out one,
 * k the smallest giving at most FIT_TRAIN_MAX training samples; *k_out gets k. */
static int thin(const gn_fit_data *d, gn_fit_data *t, int *k_out, gn_err *e)
{
    size_t ntrain = 0;
    for (size_t j = 0; j < d->n; j++)
        ntrain += !d->s[j].held;
    size_t k = (ntrain + FIT_TRAIN_MAX - 1) / FIT_TRAIN_MAX;
    if (k < 1)
        k = 1;
    *k_out = (int)k;
    *t = *d;
    t->s = malloc((d->n + 1) * sizeof *t->s);
    t->groups = malloc((d->ngroups + 1) * sizeof *t->groups);
    if (!t->s || !t->groups) {
        free(t->s), free(t->groups);
        memset(t, 0, sizeof *t);
        return gn_err_set(e, GN_ENOMEM, "report: out of memory for the fit budgets");
    }
    memcpy(t->groups, d->groups, d->ngroups * sizeof *t->groups);
    t->cap = d->n + 1, t->gcap = d->ngroups + 1;
    for (size_t g = 0; g < d->ngroups; g++)
        t->groups[g].n = 0;
    size_t n = 0, seen = 0;
    for (size_t j = 0; j < d->n; j++) {
        gn_fit_sample s = d->s[j];
        if (!s.held && seen++ % k != 0)
            continue;
        if (!s.held)
            s.w *= (double)k;
        s.nn = -1;
        t->s[n++] = s;
        t->groups[s.group].n++;
    }
    t->n = n;
    return 0;
}

static const budget quick_budgets[] = {{4, 2, 0}, {4, 20, 0}, {4, 100, 1}};

static int fit_plot(rp_ctx *c, gn_err *e)
{
    const budget *b = c->o->quick ? quick_budgets : full_budgets;
    int nb = c->o->quick ? 3 : (int)(sizeof full_budgets / sizeof full_budgets[0]);
    double t[16], rel[16], lg[16];
    char lab[16][32];
    int n = 0, every = 1;
    gn_fit_data td;
    int rc = thin(&c->d, &td, &every, e);
    if (rc)
        return rc;
    for (int k = 0; k < nb; k++) {
        rp_progress(c, "fit budgets", 0.5 * k / nb);
        gn_fit_opts o;
        gn_fit_opts_default(&o);
        o.nstarts = b[k].nstarts;
        o.max_iter = b[k].max_iter;
        o.polish = b[k].polish;
        gn_fit_result fr;
        memset(&fr, 0, sizeof fr);
        gn_err fe;
        gn_err_clear(&fe);
        if (gn_fit_walter(&td, &o, &fr, &fe) == 0) {
            t[n] = fr.seconds;
            rel[n] = fr.held.rel_rms;
            lg[n] = fr.held.log_rms;
            snprintf(lab[n], sizeof lab[n], "%d×%d%s", b[k].nstarts, b[k].max_iter,
                     b[k].polish ? "+p" : "");
            n++;
        }
        gn_fit_result_free(&fr);
    }
    free(td.s);
    free(td.groups);
    /* the stage's fit, from its row of the table */
    double st_t = c->r->row[1].seconds, st_rel = c->r->row[1].rel_rms, st_lg = c->r->row[1].log_rms;
    cairo_t *cr = rp_canvas(1060, 420);
    for (int p = 0; p < 2; p++) {
        double *v = p ? lg : rel, sv = p ? st_lg : st_rel;
        double all[17], allx[17];
        memcpy(all, v, n * sizeof *v);
        memcpy(allx, t, n * sizeof *t);
        all[n] = sv, allx[n] = st_t;
        rp_axes a = {.x = 95 + 520 * p, .y = 40, .w = 420, .h = 300, .xlog = 1, .ylog = 1};
        rp_range(allx, n + 1, 1, &a.xmin, &a.xmax);
        rp_range(all, n + 1, 1, &a.ymin, &a.ymax);
        rp_axes_draw(cr, &a, "fit wall time (s)",
                     p ? "held-out log RMS" : "held-out rel. RMS (cos-weighted)",
                     p ? "Walter fit: held-out log RMS vs time" : "Walter fit: held-out rel. RMS vs time");
        rp_line(cr, &a, t, v, n, rp_series[1], 1.2, 1);
        rp_points(cr, &a, t, v, n, rp_series[1], 4, 0);
        rp_points(cr, &a, &st_t, &sv, 1, rp_series[0], 6, 1);
        labels(cr, &a, t, v, lab, n);
        char l0[96];
        if (every > 1)
            snprintf(l0, sizeof l0, "re-run on 1/%d of the training set", every);
        else
            snprintf(l0, sizeof l0, "re-run: starts×iterations(+p polish)");
        rp_legend_item it[2] = {{l0, rp_series[1], 1, 0, 0},
                                {"the fit stage's artifact (all samples)", rp_series[0], 1, 1, 0}};
        rp_legend(cr, &a, it, 2, 0);
    }
    rp_heading(c, 2, "Error against run time");
    rp_para(c, "The Walter fit re-run with other budgets — starts of the multistart stage × "
               "trust-region iterations per solve, +p with the log polish — on every %d-th "
               "training sample (at most %d; weights scaled to match) and scored on the same "
               "held-out samples as the stage's fit (all of its samples, circled). Both axes "
               "logarithmic.",
            every, FIT_TRAIN_MAX);
    rc = rp_save(cr, c->r->out_dir, "fit_time.png", c->r, e);
    if (!rc)
        rc = rp_image(c, "fit_time.png", "fit error against wall time", e);
    return rc;
}

typedef struct tree_view {
    const gn_bxml *x;
} tree_view;

/* The tree in pab-opto vectors (its frame is RADIANCE's: φ + 90°). */
static double tree_eval(void *ctx, const double i[3], const double o[3])
{
    const tree_view *v = ctx;
    double a[3] = {-i[1], i[0], i[2]}, b[3] = {-o[1], o[0], o[2]};
    return gn_bxml_eval(v->x, a, b);
}

/* The slice cache of the trees here: coarser than the ttree stage's (1°, 256²), which
 * alone takes about as long as all the trees below (on the main job's run the trees'
 * errors against the held-out samples came out the same with either). */
#define CACHE_STEP(c) ((c)->o->quick ? 5.0 : 2.0)
#define CACHE_RES(c) ((c)->o->quick ? 64 : 128)

typedef struct tsetting {
    int max_lg;
    double tol;
} tsetting;

static const tsetting full_trees[] = {{3, 0}, {4, 0}, {5, 0}, {6, 0}, {7, 0.1}, {7, 0.03}};
static const tsetting quick_trees[] = {{3, 0}, {4, 0}, {5, 0}, {6, 0.1}};

static int tree_plot(rp_ctx *c, gn_err *e)
{
    if (!c->have[1])
        return 0;
    gn_repr *ip = &c->rep[1];
    gn_bsdf_src rs;
    gn_interp_src(ip->ip, 90, &rs);
    gn_src_cache *cache = NULL;
    double t0 = gn_store_monotonic();
    if (ip->isotropic) {
        int rc = gn_src_cache_new(&rs, CACHE_STEP(c), CACHE_RES(c), 1u, 0, &cache, e);
        if (rc)
            return rc;
        gn_src_cache_src(cache, &rs);
    }
    double tcache = gn_store_monotonic() - t0;
    const tsetting *ts = c->o->quick ? quick_trees : full_trees;
    int nt = c->o->quick ? 4 : (int)(sizeof full_trees / sizeof full_trees[0]);
    double sec[16], err[16], bytes[16], est[16];
    char lab[16][32];
    int n = 0, rc = 0;
    for (int k = 0; k < nt && !rc; k++) {
        rp_progress(c, "tensor-tree settings", 0.5 + 0.5 * k / nt);
        gn_bxml x;
        gn_bxml_init(&x, ip->isotropic ? GN_BXML_TT3 : GN_BXML_TT4);
        gn_ttree_opts o;
        gn_ttree_opts_default(&o);
        o.rank = ip->isotropic ? 3 : 4;
        o.max_lg = ts[k].max_lg;
        o.tolerance = ts[k].tol;
        gn_ttree_stats st;
        memset(&st, 0, sizeof st);
        gn_err te;
        gn_err_clear(&te);
        if (gn_ttree_build(&x.tt[GN_PART_RF], GN_PART_RF, &rs, &o, &st, &te) == 0) {
            x.has[GN_PART_RF] = 1;
            gn_bxml_prepare(&x);
            tree_view v = {&x};
            gn_bsdf_src ts2 = {.ctx = &v, .eval = tree_eval};
            gn_herr2 h;
            gn_data_errors(&c->d, 1, &ts2, 'r', 0, &h);
            sec[n] = st.seconds;
            err[n] = h.fwd.rel_rms;
            est[n] = st.est_rel_rms;
            bytes[n] = (double)st.text_bytes;
            snprintf(lab[n], sizeof lab[n], "lg %d%s%.2g", ts[k].max_lg, ts[k].tol > 0 ? " t " : "",
                     ts[k].tol > 0 ? ts[k].tol : 0.0);
            if (ts[k].tol <= 0)
                snprintf(lab[n], sizeof lab[n], "lg %d", ts[k].max_lg);
            n++;
        }
        gn_bxml_free(&x);
    }
    gn_src_cache_free(cache);
    /* the ttree stage's rf tree: its build seconds (metrics.parts.rf) and held-out error */
    double sg_t = NAN, sg_e = c->r->row[3].rel_rms_r;
    for (int k = 0; k < c->pr.nstages; k++)
        if (strcmp(c->pr.stage[k].name, "ttree") == 0 && c->pr.stage[k].metrics) {
            json_error_t je;
            json_t *m = json_loads(c->pr.stage[k].metrics, 0, &je);
            json_t *rf = json_object_get(json_object_get(json_array_get(m, 0), "parts"), "rf");
            if (json_is_number(json_object_get(rf, "seconds")))
                sg_t = json_number_value(json_object_get(rf, "seconds"));
            json_decref(m);
        }
    cairo_t *cr = rp_canvas(1060, 420);
    for (int p = 0; p < 2; p++) {
        double *v = p ? bytes : err;
        rp_axes a = {.x = 95 + 520 * p, .y = 40, .w = 420, .h = 300, .xlog = 1, .ylog = 1};
        double xs[17];
        memcpy(xs, sec, n * sizeof *sec);
        xs[n] = sg_t;
        rp_range(xs, n + 1, 1, &a.xmin, &a.xmax);
        double both[40];
        memcpy(both, v, n * sizeof *v);
        if (!p)
            memcpy(both + n, est, n * sizeof *est);
        both[p ? n : 2 * n] = p ? NAN : sg_e;
        rp_range(both, (p ? n : 2 * n) + 1, 1, &a.ymin, &a.ymax);
        rp_axes_draw(cr, &a, "tree build time (s)",
                     p ? "tree text size (bytes)" : "relative RMS error (rf)",
                     p ? "tensor tree (rf): size vs build time" : "tensor tree (rf): error vs build time");
        rp_points(cr, &a, sec, v, n, rp_series[3], 4, 0);
        if (!p) {
            rp_points(cr, &a, sec, est, n, rp_series[2], 4, 1);
            rp_points(cr, &a, &sg_t, &sg_e, 1, rp_series[0], 6, 1);
        }
        labels(cr, &a, sec, v, lab, n);
        rp_legend_item it[3] = {{p ? "tree text" : "vs held-out samples", rp_series[3], 1, 0, 0},
                                {"vs the interpolant (builder's estimate)", rp_series[2], 1, 1, 0},
                                {"the ttree stage's rf tree, vs held-out", rp_series[0], 1, 1, 0}};
        rp_legend(cr, &a, it, p ? 1 : 3, 0);
    }
    rp_para(c, "Tensor trees of the reflection component (rf) of the interpolant for several "
               "depths (lg: leaves of side 2^lg at the finest) and merge tolerances (t; none: every "
               "split kept), rank %d. Error: relative RMS against the held-out samples, and the "
               "builder's estimate against the interpolant it tabulates. The trees read the "
               "interpolant through a slice cache (slices every %g°, %d² cells, coarser than the "
               "ttree stage's 1°, 256²) built once in %.2f s, not in the build times. Circled: the ttree stage's own rf tree (depth and tolerance "
               "chosen for its 0.05 budget, its build time).",
            ip->isotropic ? 3 : 4, CACHE_STEP(c), CACHE_RES(c), tcache);
    rc = rp_save(cr, c->r->out_dir, "ttree_time.png", c->r, e);
    if (!rc)
        rc = rp_image(c, "ttree_time.png", "tensor tree error and size against build time", e);
    return rc;
}

int rp_tradeoff(rp_ctx *c, gn_err *e)
{
    int rc = fit_plot(c, e);
    if (!rc)
        rc = tree_plot(c, e);
    return rc;
}
