/* test_acq_measure.c — gn_sim_measure (daemon/simmeasure.c) on two tiny plans (one incident
 * direction, reflection, no peak patch; tracks every 20° and every 10°) with a sample
 * function defined here and a simulator without noise or drift (an INI written here):
 *  - the sample count equals the count derived from the compiled program's tracks (the
 *    compiler runs independently of the measuring path: floor(track time · rate) + 1 per
 *    track, its waypoints and dt) and the raw primary rows in the database (SQLite);
 *  - the duration is > 0, close to the compiler's estimate, and grows with density;
 *  - the stored values, normalised (dark and beam-scan calibration), equal the sample
 *    function at the stored angles. Zero noise, no drift, no warm-up: what is left is the
 *    beam-scan integral (trapezoid over a Gaussian beam, ±radius), well under 1 %. */
#include "check.h"
#include "db_util.h"
#include "daemon.h"
#include "post.h"
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *const plan_fmt =
    "{\"sample\": {\"name\": \"acq_test\", \"symmetry\": \"isotropic\"},"
    " \"incident\": {\"list\": [[30, 0]]}, \"hemispheres\": [\"r\"],"
    " \"scan\": {\"track_step\": %g, \"theta_first\": 5, \"along_step\": 2, \"peak\": false},"
    " \"detector\": {\"gain\": \"auto\", \"integration_s\": 0.001, \"rate_hz\": 100},"
    " \"dark\": {\"every_s\": 600, \"every_steps\": 4, \"reads\": 10},"
    " \"reference\": {\"every_s\": 600, \"every_steps\": 4},"
    " \"lamp\": {\"warmup_s\": 0}}";

/* The sample: a diffuse part and a broad lobe about the mirror direction (sr⁻¹). */
static double sample_fn(void *ctx, const double i[3], const double o[3])
{
    (void)ctx;
    double c = -i[0] * o[0] - i[1] * o[1] + i[2] * o[2]; /* cos(o, mirror of i) */
    return 0.05 + 0.6 * exp((c - 1) / 0.08);
}

/* Primary samples of the plan compiled for the instrument of ini, from its tracks. */
static long long program_samples(const char *text, const char *ini, double *estimate)
{
    gn_plan p;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_plan_parse(&p, text, strlen(text), "plan", &e) == 0, "%s", e.msg);
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    CHECK_MSG(gn_sim_config_load(&cfg, ini, NULL, NULL, &e) == 0, "%s", e.msg);
    gn_program g;
    CHECK_MSG(gn_plan_compile(&p, &cfg.model, &g, &e) == 0, "%s", e.msg);
    CHECK(g.fatal == 0);
    long long n = 0;
    for (size_t s = 0; s < g.nscan; s++)
        for (size_t k = 0; k < g.scan[s].scan.ntrack; k++) {
            const gn_scan_track *t = &g.scan[s].scan.track[k];
            n += (long long)floor(t->dt * (double)(t->n - 1) * p.detector.rate_hz + 1e-9) + 1;
        }
    *estimate = g.duration;
    gn_program_free(&g);
    gn_plan_free(&p);
    return n;
}

int main(void)
{
    char dir[] = "/tmp/gn-test-acq-XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char db[256], ini[256], sql[512];
    snprintf(db, sizeof db, "%s/acq.db", dir);
    snprintf(ini, sizeof ini, "%s/quiet.ini", dir);
    FILE *f = fopen(ini, "w");
    CHECK(f != NULL);
    if (!f)
        return check_done("test_acq_measure");
    fputs("[lamp]\nnoise = 0\ndrift_per_h = 0\nwarmup_tau = 0\n"
          "[detector]\nnoise_floor = 0, 0, 0, 0, 0, 0\nshot = 0\n",
          f);
    fclose(f);

    double step[2] = {20, 10};
    gn_sim_measure_result mr[2];
    for (int k = 0; k < 2; k++) {
        char plan[1024];
        snprintf(plan, sizeof plan, plan_fmt, step[k]);
        double est = 0;
        long long expect = program_samples(plan, ini, &est);
        gn_sim_measure_cfg mc = {.db_path = db, .sim_config = ini, .sample_fn = sample_fn};
        gn_err e;
        gn_err_clear(&e);
        CHECK_MSG(gn_sim_measure(&mc, plan, strlen(plan), &mr[k], &e) == 0, "%s", e.msg);
        CHECK_MSG(!strcmp(mr[k].state, GN_STATE_DONE), "%s: %s", mr[k].state, mr[k].reason);
        CHECK(mr[k].run == k + 1);
        CHECK_MSG(mr[k].samples == expect, "measured %lld, program %lld", mr[k].samples, expect);
        snprintf(sql, sizeof sql,
                 "SELECT count(*) FROM sample WHERE stream_id IN (SELECT id FROM stream WHERE "
                 "run_id=%lld AND kind='primary' AND normalised=0)",
                 mr[k].run);
        CHECK_MSG(db_scalar(db, sql) == expect, "stored %lld, program %lld", db_scalar(db, sql),
                  expect);
        CHECK(mr[k].duration_s > 0);
        CHECK_NEAR(mr[k].duration_s, est, 0.05, 0);
        CHECK_NEAR(mr[k].estimated_s, est, 1e-9, 1); /* the estimate the core recorded */
        CHECK(mr[k].wall_s > 0);
        fprintf(stderr, "track_step %g: %lld samples, %.1f s (estimate %.1f s), wall %.2f s\n",
                step[k], mr[k].samples, mr[k].duration_s, est, mr[k].wall_s);

        /* normalised values against the sample function at the stored angles */
        gn_norm_report nr;
        CHECK_MSG(gn_normalise_path(db, mr[k].run, &nr, &e) == 0, "%s", e.msg);
        gn_fit_data d;
        gn_fit_data_init(&d);
        CHECK_MSG(gn_fit_data_load_store_flags(&d, db, mr[k].run, 0, &e) == 0, "%s", e.msg);
        CHECK((long long)d.n == expect);
        double worst = 0;
        size_t bad = 0;
        for (size_t j = 0; j < d.n; j++) {
            double t = sample_fn(NULL, d.s[j].i, d.s[j].o);
            if (t <= 0 && d.s[j].y == 0)
                continue; /* shaded by the head: both zero */
            double r = fabs(d.s[j].y - t) / t;
            worst = fmax(worst, r);
            bad += !(r < 0.005);
        }
        CHECK_MSG(bad == 0, "%zu of %zu normalised values off by more than 0.5 %% (worst %.3g)",
                  bad, d.n, worst);
        fprintf(stderr, "  normalised vs sample function: worst relative difference %.2e\n", worst);
        gn_fit_data_free(&d);
    }
    CHECK(mr[1].samples > mr[0].samples);
    CHECK(mr[1].duration_s > mr[0].duration_s);

    /* a refused plan is an error naming the problem, no run */
    gn_sim_measure_cfg mc = {.db_path = db, .sim_config = ini, .sample_fn = sample_fn};
    gn_sim_measure_result bad;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_sim_measure(&mc, "{\"sample\": 1}", 13, &bad, &e) != 0 && e.msg[0]);
    gn_sim_measure_cfg none = {.db_path = db};
    gn_err_clear(&e);
    CHECK(gn_sim_measure(&none, "{}", 2, &bad, &e) == GN_EINVAL);

    const char *suf[] = {"", "-wal", "-shm", ".lock"};
    for (int k = 0; k < 4; k++) {
        snprintf(sql, sizeof sql, "%s%s", db, suf[k]);
        unlink(sql);
    }
    unlink(ini);
    rmdir(dir);
    return check_done("test_acq_measure");
}
