/* acq.c — the acquisition's error against measurement duration (issue 12 §3). Plans of
 * increasing density are derived from the run's own plan (coarser tracks, peak patches and
 * along-track readings; the sparsest without peak patches and, outside quick mode, with
 * every other incident direction) and each is
 * measured on the simulator in-process (gn_sim_measure, a virtual clock) with the run's
 * Walter fit as the sample — the fitted material is the truth here. Each new run is
 * normalised from its own darks and beam scans, the WKB14 interpolant is built from it
 * (the representation the scene's tensor trees are tabulated from), and its relative RMS
 * error against the Walter fit is taken per side over a fixed set of direction pairs:
 * half uniform in projected solid angle, half drawn from the Walter model itself (where its
 * energy is), θo ≤ 85° (what the instrument reaches), incidence spread over the run's range.
 * One PNG (error over duration in hours, one point per plan labelled with its samples), a
 * table, and report.json's "acquisition" rows. The runs go into a temporary database that
 * is removed afterwards. */
#include "internal.h"

#include "daemon.h"
#include "sim.h"

#include <jansson.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define ACQ_MAX GN_REPORT_MAX_ACQ
#define ACQ_PAIRS 1200       /* direction pairs per side */
#define ACQ_MAX_THETA_O 85.0 /* the simulated instrument's reach (sim.ini [reach]) */
/* Primary samples of the densest derived plan: its reading rate is lowered to stay under
 * (the main job's run holds 660 000; measuring runs at roughly 10⁴ samples per wall s). */
#define ACQ_BUDGET(c) ((c)->o->quick ? 6000 : 50000)
#define ACQ_MIN_RATE 20.0 /* readings/s: the budget gives way below this */
#define ACQ_REF_READS 8.0 /* readings per beam-scan row at least */

/* Spacing factors of the derived plans, sparsest first. */
static const double full_levels[] = {4, 2, 1};
static const double quick_levels[] = {2, 1};

static uint64_t rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static double rng_u(uint64_t *s)
{
    return (double)(rng_next(s) >> 11) * (1.0 / 9007199254740992.0);
}

/* The evaluation set: per side (0 R, 1 T) ACQ_PAIRS pairs (i, o) and the truth there. */
typedef struct pairs {
    double (*i)[3], (*o)[3], *f;
    int n[2];
} pairs;

/* A direction uniform in projected solid angle on the side of sign s, θ ≤ ACQ_MAX_THETA_O. */
static void cos_dir(uint64_t *rs, double s, double o[3])
{
    double zmin = cos(ACQ_MAX_THETA_O * M_PI / 180);
    for (;;) {
        double u1 = rng_u(rs), u2 = rng_u(rs);
        double r = sqrt(u1), z = sqrt(1 - u1);
        if (z < zmin)
            continue;
        o[0] = r * cos(2 * M_PI * u2), o[1] = r * sin(2 * M_PI * u2), o[2] = s * z;
        return;
    }
}

static int make_pairs(const gn_walter *m, const gn_plan *p, int sides, pairs *P, gn_err *e)
{
    memset(P, 0, sizeof *P);
    P->i = malloc(2 * ACQ_PAIRS * sizeof *P->i);
    P->o = malloc(2 * ACQ_PAIRS * sizeof *P->o);
    P->f = malloc(2 * ACQ_PAIRS * sizeof *P->f);
    if (!P->i || !P->o || !P->f)
        return gn_err_set(e, GN_ENOMEM, "report: out of memory for the acquisition pairs");
    double th0 = 180, th1 = 0, ph0 = 720, ph1 = -360;
    for (size_t k = 0; k < p->nincident; k++) {
        th0 = fmin(th0, p->incident[k][0]), th1 = fmax(th1, p->incident[k][0]);
        ph0 = fmin(ph0, p->incident[k][1]), ph1 = fmax(ph1, p->incident[k][1]);
    }
    uint64_t rs = 12345;
    double zmin = cos(ACQ_MAX_THETA_O * M_PI / 180);
    for (int sd = 0; sd < 2; sd++) {
        if (!(sides & (1 << sd)))
            continue;
        for (int k = 0; k < ACQ_PAIRS; k++) {
            size_t j = (size_t)sd * ACQ_PAIRS + (size_t)k;
            double *i = P->i[j], *o = P->o[j];
            gn_dir_from_pab(th0 + (th1 - th0) * rng_u(&rs), ph0 + (ph1 - ph0) * rng_u(&rs), i);
            double s = (i[2] >= 0 ? 1 : -1) * (sd ? -1 : 1); /* the sign of o's side */
            int got = 0;
            for (int t = 0; t < 16 && (k & 1) && !got; t++) { /* from the model */
                double u[3] = {rng_u(&rs), rng_u(&rs), rng_u(&rs)};
                gn_bsdf_sample bs;
                if (gn_walter_sample(m, i, u, &bs) == 0 && bs.lobe != GN_LOBE_NONE &&
                    bs.o[2] * s >= zmin) {
                    memcpy(o, bs.o, sizeof bs.o);
                    got = 1;
                }
            }
            if (!got)
                cos_dir(&rs, s, o);
            P->f[j] = gn_walter_value(m, i, o);
        }
        P->n[sd] = ACQ_PAIRS;
    }
    return 0;
}

static void pairs_free(pairs *P)
{
    free(P->i), free(P->o), free(P->f);
}

/* rel. RMS √(Σ(f̂ − f)²/Σf²) of the interpolant over the pairs of side sd (heldout.c's). */
static double rel_rms(const gn_interp *ip, const pairs *P, int sd)
{
    if (!P->n[sd])
        return NAN;
    double se = 0, ss = 0;
    for (int k = 0; k < P->n[sd]; k++) {
        size_t j = (size_t)sd * ACQ_PAIRS + (size_t)k;
        double d = gn_interp_eval(ip, P->i[j], P->o[j]) - P->f[j];
        se += d * d;
        ss += P->f[j] * P->f[j];
    }
    return ss > 0 ? sqrt(se / ss) : NAN;
}

/* The reading rate of a derived plan: the run's × f/m, but not below ACQ_MIN_RATE (or the
 * run's own rate when that is lower). */
static double derived_rate(const gn_plan *p, double f, double m)
{
    return fmax(fmin(p->detector.rate_hz, ACQ_MIN_RATE), p->detector.rate_hz * f / m);
}

/* One derived plan's JSON: the run's plan with the track and peak-patch spacings × m, the
 * reading rate r' = derived_rate (the run's r × f/m) and the waypoint spacing along the
 * tracks × r/r', and, when sparsest, no peak patches and, when thin, every other incident
 * direction (and the last). Along a track the head runs at the speed its axes allow between
 * waypoints, but never faster than one waypoint per reading: scaling the waypoint spacing
 * inversely to the rate keeps a track's speed (and so its duration) while the readings along
 * it become r'/r times as many. The beam scans' dwell per step grows where the rate would
 * leave fewer than ACQ_REF_READS readings per row, so that the references (the calibration)
 * stay sampled. */
static char *derive(json_t *root, const gn_plan *p, double m, double f, int sparsest, int thin)
{
    json_t *r = json_deep_copy(root);
    json_t *sc = json_object_get(r, "scan"), *det = json_object_get(r, "detector");
    if (!json_is_object(sc)) {
        sc = json_object();
        json_object_set_new(r, "scan", sc);
    }
    if (!json_is_object(det)) {
        det = json_object();
        json_object_set_new(r, "detector", det);
    }
    json_object_set_new(sc, "track_step", json_real(fmin(45, p->scan.track_step * m)));
    double rate = derived_rate(p, f, m);
    json_object_set_new(sc, "along_step",
                        json_real(fmin(45, p->scan.along_step * p->detector.rate_hz / rate)));
    if (p->scan.peak && sparsest)
        json_object_set_new(sc, "peak", json_false());
    else if (p->scan.peak)
        json_object_set_new(sc, "peak_step", json_real(fmin(10, p->scan.peak_step * m)));
    json_object_set_new(det, "rate_hz", json_real(rate));
    json_t *ref = json_object_get(r, "reference");
    double steps = 2 * floor(p->beam.radius / p->beam.step + 1e-9); /* per row */
    double dwell = fmin(1, fmax(p->beam.dwell, ACQ_REF_READS / (rate * fmax(1, steps))));
    if (json_is_object(ref) && dwell > p->beam.dwell)
        json_object_set_new(ref, "dwell_s", json_real(dwell));
    json_t *list = json_array();
    for (size_t k = 0; k < p->nincident; k++)
        if (!thin || k % 2 == 0 || k + 1 == p->nincident)
            json_array_append_new(list, json_pack("[f,f]", p->incident[k][0], p->incident[k][1]));
    json_object_set_new(r, "incident", json_pack("{s:o}", "list", list));
    json_object_del(r, "start_at");
    json_t *lim = json_object_get(r, "limits");
    if (json_is_object(lim))
        json_object_del(lim, "max_hours"); /* the derived plan is no longer than the run's */
    char *t = json_dumps(r, JSON_COMPACT);
    json_decref(r);
    return t;
}

/* Compiled primary samples of plan text (the built-in instrument); −1 when it cannot run. */
static long long compiled_samples(const char *text)
{
    gn_plan p;
    gn_err e;
    gn_err_clear(&e);
    if (gn_plan_parse(&p, text, strlen(text), "derived plan", &e))
        return -1;
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    gn_program g;
    long long n = -1;
    if (gn_plan_compile(&p, &cfg.model, &g, &e) == 0) {
        n = g.fatal ? -1 : g.samples;
        gn_program_free(&g);
    }
    gn_plan_free(&p);
    return n;
}

static double walter_fn(void *ctx, const double i[3], const double o[3])
{
    return gn_walter_value(ctx, i, o);
}

typedef struct prog_fwd {
    rp_ctx *c;
    int k, n;
    char what[64];
} prog_fwd;

static void on_measure(void *ctx, double frac)
{
    prog_fwd *f = ctx;
    rp_progress(f->c, f->what, ((double)f->k + 0.8 * fmin(1, fmax(0, frac))) / f->n);
}

static void rm_db(const char *p)
{
    char b[4200];
    const char *suf[] = {"", "-wal", "-shm", ".lock"};
    for (int k = 0; k < 4; k++) {
        snprintf(b, sizeof b, "%s%s", p, suf[k]);
        unlink(b);
    }
}

/* Measure plan text into db, normalise, interpolate, score: one row. */
static int one_plan(rp_ctx *c, const char *db, const char *text, const pairs *P, prog_fwd *pf,
                    gn_report_acq *row, gn_err *e)
{
    double w0 = gn_store_monotonic();
    gn_sim_measure_cfg mc = {.db_path = db,
                             .sample_fn = walter_fn,
                             .sample_ctx = &c->rep[0].m,
                             .progress = on_measure,
                             .progress_ctx = pf};
    gn_sim_measure_result mr;
    int rc = gn_sim_measure(&mc, text, strlen(text), &mr, e);
    if (rc)
        return rc;
    if (strcmp(mr.state, GN_STATE_DONE) != 0)
        return gn_err_set(e, GN_ESTATE,
                          "report: acquisition plan %s: the simulated run ended %s: %s", row->plan,
                          mr.state, mr.reason);
    row->samples = mr.samples;
    row->duration_s = mr.duration_s;
    rp_progress(c, pf->what, (pf->k + 0.85) / pf->n);
    gn_norm_report nr;
    if ((rc = gn_normalise_path(db, mr.run, &nr, e)))
        return rc;
    gn_fit_data d;
    gn_fit_data_init(&d);
    rc = gn_fit_data_load_store_flags(&d, db, mr.run, GN_FIT_SKIP_FLAGS, e);
    if (!rc)
        rc = gn_fit_data_weights(&d, 8, e);
    gn_interp *ip = NULL;
    if (!rc) {
        gn_interp_opts io;
        gn_interp_opts_default(&io);
        rp_progress(c, pf->what, (pf->k + 0.9) / pf->n);
        rc = gn_interp_build(&d, &io, &ip, NULL, e);
    }
    gn_fit_data_free(&d);
    if (rc)
        return rc;
    row->rel_rms_r = rel_rms(ip, P, 0);
    row->rel_rms_t = rel_rms(ip, P, 1);
    gn_interp_free(ip);
    row->wall_s = gn_store_monotonic() - w0;
    return 0;
}

/* Point labels beside the markers. */
static void labels(cairo_t *cr, const rp_axes *a, const gn_report_acq *r, const double *y, int n)
{
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    for (int k = 0; k < n; k++) {
        if (!(isfinite(y[k]) && y[k] > 0))
            continue;
        char b[48];
        snprintf(b, sizeof b, "%lld samples", r[k].samples);
        rp_text(cr, rp_px(a, r[k].duration_s / 3600) + 7, rp_py(a, y[k]) - 7, b, 9, 0, 0);
    }
}

static int plot(rp_ctx *c, const gn_report_acq *r, int n, gn_err *e)
{
    double x[ACQ_MAX], yr[ACQ_MAX], yt[ACQ_MAX], all[2 * ACQ_MAX];
    for (int k = 0; k < n; k++) {
        x[k] = r[k].duration_s / 3600;
        yr[k] = r[k].rel_rms_r, yt[k] = r[k].rel_rms_t;
        all[k] = yr[k], all[n + k] = yt[k];
    }
    cairo_t *cr = rp_canvas(760, 440);
    rp_axes a = {.x = 95, .y = 40, .w = 630, .h = 330, .xlog = 0, .ylog = 1};
    rp_range(x, n, 0, &a.xmin, &a.xmax);
    double pad = fmax(0.05 * (a.xmax - a.xmin), 0.02);
    a.xmin = fmax(0, a.xmin - pad), a.xmax += 3 * pad; /* room for the labels */
    rp_range(all, 2 * n, 1, &a.ymin, &a.ymax);
    a.ymin /= 1.5, a.ymax *= 1.5;
    rp_axes_draw(cr, &a, "measurement duration (h, instrument clock)", "rel. RMS vs the Walter fit",
                 "acquisition: interpolant error vs duration");
    int nl = 1;
    if (c->has_t) { /* under R: R's dots stay visible where the two meet */
        rp_line(cr, &a, x, yt, n, rp_series[1], 1.2, 1);
        rp_points(cr, &a, x, yt, n, rp_series[1], 6, 2);
        nl = 2;
    }
    rp_line(cr, &a, x, yr, n, rp_series[2], 1.2, 0);
    rp_points(cr, &a, x, yr, n, rp_series[2], 4, 0);
    labels(cr, &a, r, yr, n);
    rp_legend_item it[2] = {{"reflection (R)", rp_series[2], 1, 0, 0},
                            {"transmission (T)", rp_series[1], 1, 2, 1}};
    double ly[2 * ACQ_MAX], lx[2 * ACQ_MAX];
    for (int k = 0; k < n; k++)
        lx[k] = lx[n + k] = x[k], ly[k] = yr[k], ly[n + k] = yt[k];
    rp_legend(cr, &a, it, nl, rp_legend_corner(cr, &a, it, nl, lx, ly, 2 * n));
    int rc = rp_save(cr, c->r->out_dir, "acq_time.png", c->r, e);
    if (!rc)
        rc = rp_image(c, "acq_time.png", "acquisition error against measurement duration", e);
    return rc;
}

static json_t *jnum(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

/* report.json (table.c wrote it) gets "acquisition": one object per row. */
static int add_json(rp_ctx *c, const gn_report_acq *r, int n, gn_err *e)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/report.json", c->r->out_dir);
    json_error_t je;
    json_t *o = json_load_file(path, 0, &je);
    if (!o)
        o = json_object();
    json_t *a = json_array();
    int bad = 0;
    for (int k = 0; k < n; k++) {
        json_t *w = json_pack("{s:s,s:I,s:o,s:o,s:o,s:o,s:f,s:o,s:f,s:I}", "plan", r[k].plan,
                              "samples", (json_int_t)r[k].samples, "duration_s",
                              jnum(r[k].duration_s), "rel_rms_r", jnum(r[k].rel_rms_r), "rel_rms_t",
                              jnum(r[k].rel_rms_t), "wall_s", jnum(r[k].wall_s), "track_step",
                              r[k].track_step, "peak_step", jnum(r[k].peak_step), "rate_hz",
                              r[k].rate_hz, "incident", (json_int_t)r[k].nincident);
        bad |= !w || json_array_append_new(a, w) != 0;
    }
    if (bad) {
        json_decref(a);
        json_decref(o);
        return gn_err_set(e, GN_ENOMEM, "%s: cannot build the acquisition rows", path);
    }
    json_object_set_new(o, "acquisition", a);
    int rc = json_dump_file(o, path, JSON_INDENT(1) | JSON_REAL_PRECISION(17));
    json_decref(o);
    return rc ? gn_err_set(e, GN_EIO, "%s: cannot write", path) : 0;
}

static void fmtg(char *b, size_t n, double v)
{
    if (isfinite(v))
        snprintf(b, n, "%.4g", v);
    else
        snprintf(b, n, "–");
}

static void table(rp_ctx *c, const gn_report_acq *r, int n)
{
    enum { NC = 7 };
    char cells[(ACQ_MAX + 1) * NC][sizeof((gn_report_acq *)0)->plan];
    const char *ptr[(ACQ_MAX + 1) * NC];
    static const char *const head[NC] = {"plan",       "samples",    "duration (s)", "duration (h)",
                                         "rel. RMS R", "rel. RMS T", "wall time (s)"};
    for (int k = 0; k < NC; k++)
        snprintf(cells[k], sizeof cells[k], "%s", head[k]);
    for (int k = 0; k < n; k++) {
        char(*cl)[96] = &cells[(k + 1) * NC];
        memcpy(cl[0], r[k].plan, sizeof r[k].plan); /* same size, NUL-terminated */
        snprintf(cl[1], 96, "%lld", r[k].samples);
        snprintf(cl[2], 96, "%.1f", r[k].duration_s);
        snprintf(cl[3], 96, "%.3f", r[k].duration_s / 3600);
        fmtg(cl[4], 96, r[k].rel_rms_r);
        fmtg(cl[5], 96, r[k].rel_rms_t);
        snprintf(cl[6], 96, "%.2f", r[k].wall_s);
    }
    for (int k = 0; k < (n + 1) * NC; k++)
        ptr[k] = cells[k];
    rp_table(c, NC, n, ptr);
}

int rp_acq(rp_ctx *c, gn_err *e)
{
    rp_heading(c, 2, "Acquisition: error against measurement duration");
    gn_store *s = NULL;
    char *text = NULL;
    int rc = gn_store_open(&s, c->db, GN_STORE_RDONLY, e);
    if (!rc)
        rc = gn_store_run_plan(s, c->run, &text, e);
    gn_store_close(s);
    if (rc)
        return rc;
    if (!text || c->rep[0].kind != GN_REPR_FIT) {
        rp_para(c,
                "Run %lld has no measurement plan (it was imported, not measured by goniod): "
                "no plans to derive.",
                (long long)c->run);
        free(text);
        return 0;
    }
    gn_plan p;
    char name[64];
    snprintf(name, sizeof name, "run %lld plan", (long long)c->run);
    rc = gn_plan_parse(&p, text, strlen(text), name, e);
    json_error_t je;
    json_t *root = rc ? NULL : json_loads(text, 0, &je);
    free(text);
    if (rc)
        return rc;
    if (!root) {
        gn_plan_free(&p);
        return gn_err_set(e, GN_EFORMAT, "%s: %s", name, je.text);
    }
    const double *lv = c->o->quick ? quick_levels : full_levels;
    int n = c->o->quick ? 2 : 3;
    /* the reading-rate factor that keeps the densest plan within the budget (samples are
     * about proportional to it: a few compiles settle it) */
    double rate_f = 1;
    for (int it = 0; it < 4; it++) {
        char *dense = derive(root, &p, lv[n - 1], rate_f, 0, 0);
        long long ns = dense ? compiled_samples(dense) : -1;
        free(dense);
        if (ns <= ACQ_BUDGET(c) || derived_rate(&p, rate_f, lv[n - 1]) <= ACQ_MIN_RATE)
            break;
        rate_f *= 0.97 * ACQ_BUDGET(c) / (double)ns;
    }
    int sides = 0;
    for (int k = 0; k < p.nhemis; k++)
        sides |= p.hemis[k] == 't' ? 2 : 1;
    pairs P;
    rc = make_pairs(&c->rep[0].m, &p, sides, &P, e);
    char dir[] = "/tmp/gonio-acq-XXXXXX", db[4200];
    if (!rc && !mkdtemp(dir))
        rc = gn_err_set(e, GN_EIO, "report: cannot create a temporary directory in /tmp");
    snprintf(db, sizeof db, "%s/acq.db", dir);
    gn_report_acq *row = c->r->acq;
    int done = 0;
    char failed[sizeof row->plan + sizeof((gn_err *)0)->msg + 32] = "";
    for (int k = 0; k < n && !rc; k++) {
        int thin = !c->o->quick && k == 0 && p.nincident >= 3;
        char *t = derive(root, &p, lv[k], rate_f, k == 0, thin);
        if (!t) {
            rc = gn_err_set(e, GN_ENOMEM, "report: out of memory for a derived plan");
            break;
        }
        gn_report_acq *w = &row[k];
        memset(w, 0, sizeof *w);
        w->track_step = fmin(45, p.scan.track_step * lv[k]);
        w->peak_step = p.scan.peak && k > 0 ? fmin(10, p.scan.peak_step * lv[k]) : NAN;
        w->rate_hz = derived_rate(&p, rate_f, lv[k]);
        w->nincident =
            thin ? (int)((p.nincident + 1) / 2 + (p.nincident % 2 == 0)) : (int)p.nincident;
        snprintf(w->plan, sizeof w->plan, "tracks %.3g°, %.4g Hz, %d incident%s", w->track_step,
                 w->rate_hz, w->nincident,
                 isfinite(w->peak_step) ? ""
                 : p.scan.peak          ? ", no peak patch"
                                        : "");
        prog_fwd pf = {c, k, n, ""};
        snprintf(pf.what, sizeof pf.what, "acquisition: plan %d/%d", k + 1, n);
        gn_err pe;
        gn_err_clear(&pe);
        int prc = one_plan(c, db, t, &P, &pf, w, &pe);
        free(t);
        if (prc == GN_ENOMEM) {
            rc = gn_err_set(e, prc, "%s", pe.msg);
        } else if (prc) { /* a plan the simulator cannot run: said in the report, not fatal */
            snprintf(failed, sizeof failed, "plan %d (%s): %s", k + 1, w->plan, pe.msg);
            break;
        } else {
            done++;
        }
    }
    if (dir[strlen(dir) - 1] != 'X') {
        rm_db(db);
        rmdir(dir);
    }
    json_decref(root);
    pairs_free(&P);
    if (rc) {
        gn_plan_free(&p);
        return rc;
    }
    c->r->nacq = done;
    if (failed[0])
        rp_para(c, "Not measured: %s.", failed);
    char extra[160] = "";
    int thin = !c->o->quick && p.nincident >= 3;
    if (p.scan.peak || thin)
        snprintf(extra, sizeof extra, "; the sparsest%s%s%s",
                 p.scan.peak ? " without peak patches" : "", p.scan.peak && thin ? " and" : "",
                 thin ? " with every other incident direction (and the last)" : "");
    rp_para(c,
            "Plans derived from the run's own plan (tracks every %.3g°, %g readings/s, %zu "
            "incident directions), sparsest first: the track and peak-patch spacings and the "
            "spacing of the readings along the tracks × %s (the reading rate lowered, the "
            "head's speed along a track kept; not below %g readings/s), the densest aimed at %d "
            "samples%s. Each was "
            "measured on the simulator (built-in instrument, virtual clock) with the run's "
            "Walter fit as the sample, normalised from its own darks and beam scans, and "
            "interpolated (WKB14). Error: relative RMS sqrt(sum (f^-f)^2 / sum f^2) of the "
            "interpolant against the Walter fit over %d fixed direction pairs per side (half "
            "uniform in projected solid angle, half drawn from the Walter model; θo ≤ %.0f°; "
            "θi across the plan's range). Duration: the instrument clock from the run's start "
            "to its end (warm-up, darks, references, moves and tracks).",
            p.scan.track_step, p.detector.rate_hz, p.nincident, c->o->quick ? "2, 1" : "4, 2, 1",
            ACQ_MIN_RATE, ACQ_BUDGET(c), extra, ACQ_PAIRS, ACQ_MAX_THETA_O);
    gn_plan_free(&p);
    if (done == 0)
        return 0;
    table(c, row, done);
    rc = plot(c, row, done, e);
    if (!rc)
        rc = add_json(c, row, done, e);
    return rc;
}
