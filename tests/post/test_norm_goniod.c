/* test_norm_goniod.c — the whole chain as a lab runs it: goniod's core measures a known
 * sample on the simulator (virtual clock) — darks at every gain, beam-scan references,
 * the monitor — and the normaliser turns that raw capture into a BSDF from what the
 * capture recorded alone (never the simulator's detector scale). Checked against the
 * truth evaluated independently (the long-double textbook formulas of tests/bsdf, at the
 * directions the samples were tagged with):
 *   - a Walter sample, three incident directions, both hemispheres: median relative error
 *     within the simulated noise (the stored σ), the albedo over the measured points
 *     within 0.5 % of the truth's over the same points;
 *   - the same with a lamp that drifts 5 % over the run: the ratio to the truth has no
 *     trend in time (while the raw signal does);
 *   - a thin sheet (transmission only of a mirrored lobe) and a 1:1e5 dynamic-range
 *     sample (a narrow metallic lobe over a faint diffuse base): correct at both ends;
 *   - the Walter fit of the normalised capture (the gonio binary, as a user runs it)
 *     recovers αr, αt and η within 3 %. */
#include "bsdf_ref.h"
#include "check.h"
#include "daemon.h"
#include "normtest.h"

#include <jansson.h>
#include <time.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-normgd-XXXXXX";

static void nap(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

/* Measure `plan` on a simulator configured by `ini`; 0 when the run is done. */
static int measure(const char *name, const char *ini_text, const char *plan, char *db, size_t n)
{
    char ini[300];
    snprintf(ini, sizeof ini, "%s/%s.ini", tmp, name);
    snprintf(db, n, "%s/%s.db", tmp, name);
    FILE *f = fopen(ini, "w");
    fputs(ini_text, f);
    fclose(f);
    gn_core_cfg cfg = {.db_path = db, .sim_config = ini, .clock_virtual = 1,
                       .commit_interval = 0.2, .suspend_retry_s = 20, .max_retries = 3};
    gn_err e;
    gn_err_clear(&e);
    gn_core *c;
    if (gn_core_open(&c, &cfg, &e)) {
        CHECK_MSG(0, "%s: %s", name, e.msg);
        return -1;
    }
    long long run;
    int rc = gn_core_submit(c, plan, strlen(plan), NAN, &run, &e);
    CHECK_MSG(rc == 0, "%s: %s", name, e.msg);
    gn_core_status st;
    for (int k = 0; k < 30000 && !rc; k++) {
        gn_core_status_get(c, &st);
        if (!strcmp(st.state, GN_STATE_DONE) || !strcmp(st.state, GN_STATE_FAILED))
            break;
        nap(0.01);
    }
    gn_core_status_get(c, &st);
    gn_core_close(c);
    CHECK_MSG(!strcmp(st.state, GN_STATE_DONE), "%s: %s (%s)", name, st.state, st.reason);
    if (rc || strcmp(st.state, GN_STATE_DONE))
        return -1;
    gn_norm_report rep;
    rc = gn_normalise_path(db, 1, &rep, &e);
    CHECK_MSG(rc == 0, "%s: normalise: %s", name, e.msg);
    return rc;
}

static void dir_of(double th, double ph, double v[3])
{
    double t = th * M_PI / 180, p = ph * M_PI / 180;
    v[0] = sin(t) * cos(p), v[1] = sin(t) * sin(p), v[2] = cos(t);
}

/* The truth at a normalised sample (incident θi, φi = 0 of its stream). */
static double truth(const gn_walter_params *p, const nt_sample *s)
{
    double i[3], o[3];
    dir_of(s->theta_i, 0, i);
    dir_of(s->x.theta, s->x.phi, o);
    return (double)ref_f(p, i, o);
}

typedef struct stats {
    double med_rel, med_sigma, albedo_ratio, slope_total;
    size_t n;
} stats;

/* Compare the normalised samples with the truth where it is at least `lo` (and at most
 * `hi`) sr⁻¹. */
static stats compare(const nt_set *s, const gn_walter_params *p, double lo, double hi)
{
    stats r = {NAN, NAN, NAN, NAN, 0};
    double *rel = malloc(s->n * sizeof *rel), *sig = malloc(s->n * sizeof *sig);
    double *t = malloc(s->n * sizeof *t), *y = malloc(s->n * sizeof *y), *w = malloc(s->n * sizeof *w);
    double num = 0, den = 0, t0 = INFINITY, t1 = -INFINITY;
    for (size_t k = 0; k < s->n; k++) {
        const nt_sample *x = &s->v[k];
        if (x->x.flags)
            continue;
        double f = truth(p, x);
        if (!(f >= lo && f <= hi))
            continue;
        double c = fabs(cos(x->x.theta * M_PI / 180)), sn = sin(x->x.theta * M_PI / 180);
        num += x->x.v[0] * c * sn;
        den += f * c * sn;
        rel[r.n] = fabs(x->x.v[0] / f - 1);
        sig[r.n] = x->x.sigma / f;
        t[r.n] = x->x.t;
        y[r.n] = x->x.v[0] / f;
        w[r.n] = 1 / fmax(1e-12, sig[r.n] * sig[r.n]);
        t0 = fmin(t0, x->x.t), t1 = fmax(t1, x->x.t);
        r.n++;
    }
    if (r.n > 10) {
        double a, b, sb;
        nt_line(t, y, w, r.n, &a, &b, &sb);
        r.slope_total = b * (t1 - t0) / a;
        r.med_rel = nt_median(rel, r.n);
        r.med_sigma = nt_median(sig, r.n);
        r.albedo_ratio = num / den;
    }
    free(rel), free(sig), free(t), free(y), free(w);
    return r;
}

static const char *const walter_ini_sample =
    "[sample]\nmodel = walter\nkd = 0.05\nksr = 0.9\nf0r = 0.04\nalpha_r = 0.15\nkst = 0.8\n"
    "f0t = 0.04\nalpha_t = 0.25\neta = 1.5\n";
static const gn_walter_params walter_p = {.model = GN_MODEL_WALTER, .kd = 0.05, .ksr = 0.9,
                                          .f0r = 0.04, .alpha_r = 0.15, .kst = 0.8, .f0t = 0.04,
                                          .alpha_t = 0.25, .eta_i = 1, .eta_o = 1.5};

static const char *const plan_fmt =
    "{\"sample\": {\"name\": \"%s\"}, \"incident\": {\"list\": %s}, \"hemispheres\": %s,"
    " \"scan\": {\"track_step\": %g, \"along_step\": 1, \"peak\": %s, \"peak_radius\": 8,"
    " \"peak_step\": %g}, \"detector\": {\"integration_s\": 0.001},"
    " \"dark\": {\"every_steps\": 30, \"reads\": 20},"
    " \"reference\": {\"every_steps\": 30, \"scan_step\": 0.5}, \"lamp\": {\"warmup_s\": 0},"
    " \"limits\": {\"lamp_band\": 0.2, \"monitor_drift\": 0.2}}";

static void walter_case(const char *name, const char *lamp, double *drift_raw)
{
    char ini[1024], plan[1024], db[300];
    snprintf(ini, sizeof ini, "[lamp]\nwarmup_tau = 2\n%s%s", lamp, walter_ini_sample);
    snprintf(plan, sizeof plan, plan_fmt, name, "[[0, 0], [30, 0], [60, 0]]", "[\"r\", \"t\"]",
             5.0, "true", 0.5);
    if (measure(name, ini, plan, db, sizeof db))
        return;
    nt_set s;
    CHECK(nt_load(db, 1, 1, &s) == 0);
    CHECK(s.streams == 6);
    stats r = compare(&s, &walter_p, 0.02, INFINITY);
    fprintf(stderr, "%s: %zu samples, median |rel err| %.4f, median sigma/f %.4f, albedo ratio "
                    "%.5f, trend %.5f\n",
            name, r.n, r.med_rel, r.med_sigma, r.albedo_ratio, r.slope_total);
    CHECK(r.n > 10000);
    /* |N(0, σ)| has median 0.674 σ. The stored σ holds the detector's noise and the
     * references'; the lamp's own per-reading flicker (0.1 % in the simulator) is in no
     * record an instrument keeps, hence the 1e-3 beside it. */
    CHECK_MSG(r.med_rel <= 1.2 * r.med_sigma + 1e-3, "%s: median error %.4g, sigma %.4g", name,
              r.med_rel, r.med_sigma);
    CHECK_MSG(fabs(r.albedo_ratio - 1) < 0.005, "%s: albedo ratio %.5f", name, r.albedo_ratio);
    CHECK_MSG(fabs(r.slope_total) < 0.005, "%s: trend %.4f over the run", name, r.slope_total);
    if (drift_raw) { /* the raw signal over the truth: the lamp's drift is there */
        nt_set raw;
        CHECK(nt_load(db, 1, 0, &raw) == 0);
        for (size_t k = 0; k < raw.n; k++)
            raw.v[k].x.sigma = 0.01 * fabs(raw.v[k].x.v[0]) + 1e-6;
        for (size_t k = 0; k < raw.n; k++) /* raw µA / (f·|cos θo|): a scale times the lamp */
            raw.v[k].x.v[0] /= fabs(cos(raw.v[k].x.theta * M_PI / 180));
        stats rr = compare(&raw, &walter_p, 0.02, INFINITY);
        *drift_raw = rr.slope_total;
        free(raw.v);
    }
    free(s.v);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    walter_case("walter", "", NULL);
    /* About 5 % over the run: the plan takes some 17 min of clock. */
    double raw_trend = 0;
    walter_case("drift", "drift_per_h = -0.18\n", &raw_trend);
    fprintf(stderr, "drift: raw trend %.4f\n", raw_trend);
    CHECK_MSG(raw_trend < -0.02, "the raw capture shows no drift (%.4f): the test is blind",
              raw_trend);

    char db[300], ini[1024], plan[1024];
    /* A thin sheet: transmission through a mirrored GGX lobe plus a diffuse part. */
    gn_walter_params thin = {.model = GN_MODEL_THIN, .kst = 0.7, .f0t = 0.04, .alpha_t = 0.2,
                             .kdt = 0.1, .eta_i = 1, .eta_o = 1};
    snprintf(ini, sizeof ini,
             "[lamp]\nwarmup_tau = 2\n[sample]\nmodel = thin\nkd = 0\nksr = 0\nkst = 0.7\n"
             "f0t = 0.04\nalpha_t = 0.2\nkdt = 0.1\n");
    snprintf(plan, sizeof plan, plan_fmt, "thin", "[[0, 0], [40, 0]]", "[\"t\"]", 5.0, "true", 0.5);
    if (!measure("thin", ini, plan, db, sizeof db)) {
        nt_set s;
        CHECK(nt_load(db, 1, 1, &s) == 0);
        stats r = compare(&s, &thin, 0.02, INFINITY);
        fprintf(stderr, "thin: %zu samples, median |rel err| %.4f (sigma %.4f), albedo %.5f\n", r.n,
                r.med_rel, r.med_sigma, r.albedo_ratio);
        CHECK(r.n > 1000);
        CHECK(r.med_rel <= 1.2 * r.med_sigma + 1e-3);
        CHECK(fabs(r.albedo_ratio - 1) < 0.005);
        free(s.v);
    }

    /* 1:1e5: a metallic lobe (f0 = 0.9, α = 0.03) over a faint Lambert base. */
    gn_walter_params dr = {.model = GN_MODEL_WALTER, .kd = 1e-3, .ksr = 1, .f0r = 0.9,
                           .alpha_r = 0.03, .kst = 0, .f0t = 0.04, .alpha_t = 0.1, .eta_i = 1,
                           .eta_o = 1.5};
    snprintf(ini, sizeof ini,
             "[lamp]\nwarmup_tau = 2\n[sample]\nmodel = walter\nkd = 1e-3\nksr = 1\nf0r = 0.9\n"
             "alpha_r = 0.03\nkst = 0\nf0t = 0.04\nalpha_t = 0.1\neta = 1.5\n");
    snprintf(plan, sizeof plan, plan_fmt, "range", "[[30, 0]]", "[\"r\"]", 10.0, "true", 0.1);
    if (!measure("range", ini, plan, db, sizeof db)) {
        nt_set s;
        CHECK(nt_load(db, 1, 1, &s) == 0);
        double fmax = 0;
        for (size_t k = 0; k < s.n; k++)
            fmax = fmax > truth(&dr, &s.v[k]) ? fmax : truth(&dr, &s.v[k]);
        double base = dr.kd / M_PI;
        CHECK_MSG(fmax / base > 1e5, "dynamic range %.3g", fmax / base);
        stats top = compare(&s, &dr, 0.1 * fmax, INFINITY);
        stats bot = compare(&s, &dr, 0, 3 * base); /* the base and the lobe's faint tail */
        fprintf(stderr, "range: 1:%.3g; peak %zu samples, median err %.4f (sigma %.4f); base %zu, "
                        "median err %.4f (sigma %.4f)\n",
                fmax / base, top.n, top.med_rel, top.med_sigma, bot.n, bot.med_rel, bot.med_sigma);
        CHECK(top.n > 20 && bot.n > 300);
        CHECK(top.med_rel <= 1.2 * top.med_sigma + 2e-3);
        CHECK(bot.med_rel <= 1.2 * bot.med_sigma + 2e-3);
        free(s.v);
    }

    /* The fit of the normalised Walter capture, through the gonio binary. */
    char cmd[800], out[300];
    snprintf(db, sizeof db, "%s/walter.db", tmp);
    snprintf(out, sizeof out, "%s/fit.json", tmp);
    snprintf(cmd, sizeof cmd, GN_BINARY_DIR "/cli/gonio fit walter --db %s --run 1 --out %s "
                              ">/dev/null 2>%s/fit.err", db, out, tmp);
    CHECK_MSG(system(cmd) == 0, "%s", cmd);
    json_error_t je;
    json_t *fit = json_load_file(out, 0, &je);
    CHECK_MSG(fit != NULL, "%s: %s", out, je.text);
    json_t *par = json_object_get(fit, "parameters");
    double ar = json_number_value(json_object_get(par, "alpha_r"));
    double at = json_number_value(json_object_get(par, "alpha_t"));
    double eta = json_number_value(json_object_get(par, "eta_o")) /
                 json_number_value(json_object_get(par, "eta_i"));
    fprintf(stderr, "fit: alpha_r %.5f alpha_t %.5f eta %.5f\n", ar, at, eta);
    CHECK_NEAR(ar, walter_p.alpha_r, 0.03, 0);
    CHECK_NEAR(at, walter_p.alpha_t, 0.03, 0);
    CHECK_NEAR(eta, 1.5, 0.03, 0);
    json_decref(fit);

    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_norm_goniod");
}
