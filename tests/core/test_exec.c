/* test_exec.c — executing single steps (daemon/exec.c) on a simulated rig on the virtual
 * clock: a step index past the program and an unknown step kind are refused with their
 * numbers; a lamp that cannot warm up in time gives up after max(7200 s, 2 × warmup_s) of
 * clock time naming the device and its driver; a stop request interrupts the warm-up
 * and a track, a dark and a reference before any reading (GN_ECANCELED); a dark reads
 * `reads` values at every gain range into the dark sink (counted: reads × ranges), a
 * reference into the reference sink only, the same count each time; a lamp that warms in
 * minutes still warms for the plan's warmup_s; the step descriptions. */
#include "check.h"
#include "daemon.h"
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct counts {
    long primary, dark, reference;
    int stop_after; /* stop() answers 1 once this many calls were made (-1: never) */
    int stops;
} counts;

static int on_primary(void *ctx, int scan, const gn_reading *r, size_t n, gn_err *e)
{
    (void)scan, (void)r, (void)e;
    ((counts *)ctx)->primary += (long)n;
    return 0;
}

static int on_dark(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    (void)r, (void)e;
    ((counts *)ctx)->dark += (long)n;
    return 0;
}

static int on_ref(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    (void)r, (void)e;
    ((counts *)ctx)->reference += (long)n;
    return 0;
}

static int on_stop(void *ctx)
{
    counts *c = ctx;
    return c->stop_after >= 0 && c->stops++ >= c->stop_after;
}

static size_t find_step(const gn_program *g, gn_step_kind kind)
{
    for (size_t k = 0; k < g->nstep; k++)
        if (g->step[k].kind == kind)
            return k;
    return g->nstep;
}

int main(void)
{
    gn_err e;
    gn_err_clear(&e);
    const char *text = "{\"sample\":{\"name\":\"x\"},\"incident\":{\"list\":[[30,0]]},"
                       "\"lamp\":{\"warmup_s\":5000},\"dark\":{\"reads\":7},"
                       "\"scan\":{\"track_step\":15}}";
    gn_plan p;
    CHECK(gn_plan_parse(&p, text, strlen(text), "x", &e) == 0);
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    cfg.model.lamp.warmup_tau = 1e6; /* warms up never, as far as this test is concerned */
    gn_program g;
    CHECK(gn_plan_compile(&p, &cfg.model, &g, &e) == 0);
    gn_sim_sample *sample = gn_sim_sample_new();
    gn_clock *clk = gn_clock_virtual_new(0);
    CHECK(gn_sim_sample_ready(sample, &e) == 0);
    gn_sim_rig rig;
    CHECK(gn_sim_rig_open(&rig, &cfg, sample, clk, &e) == 0);
    counts n = {0, 0, 0, -1, 0};
    gn_exec_sink sink = {&n, on_primary, on_dark, on_ref, on_stop};
    char want[200], buf[128];

    /* Past the end. */
    CHECK(gn_exec_step(&rig.instr, &cfg.model, &p, &g, g.nstep, &sink, &e) == GN_EINVAL);
    snprintf(want, sizeof want, "step %zu of %zu", g.nstep, g.nstep);
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    gn_err_clear(&e);
    gn_exec_describe(&p, &g, g.nstep, buf, sizeof buf);
    CHECK(strcmp(buf, "end of program") == 0);

    /* The warm-up gives up after max(7200, 2 × 5000) = 10000 s of clock time. */
    size_t w = find_step(&g, GN_STEP_WARMUP);
    CHECK(w < g.nstep);
    gn_exec_describe(&p, &g, w, buf, sizeof buf);
    CHECK(strcmp(buf, "warmup") == 0);
    double t0 = gn_clock_now(clk);
    CHECK(gn_exec_step(&rig.instr, &cfg.model, &p, &g, w, &sink, &e) == GN_EIO);
    double took = gn_clock_now(clk) - t0;
    CHECK_MSG(took >= 10000 && took < 10003, "gave up after %g s", took);
    CHECK_MSG(strncmp(e.msg, "device source (sim-source): not warm after ", 43) == 0, "%s", e.msg);
    double on_for = atof(e.msg + 43);
    CHECK_MSG(on_for >= 10000 && on_for < 10003, "%s", e.msg);
    gn_err_clear(&e);
    /* A stop request on the third poll interrupts it. */
    n.stop_after = 2, n.stops = 0;
    CHECK(gn_exec_step(&rig.instr, &cfg.model, &p, &g, w, &sink, &e) == GN_ECANCELED);
    CHECK_MSG(strcmp(e.msg, "warm-up interrupted") == 0, "%s", e.msg);
    CHECK(n.stops == 3);
    gn_err_clear(&e);
    n.stop_after = -1;

    /* A dark: 7 reads at each gain range, into the dark sink only. */
    size_t d = find_step(&g, GN_STEP_DARK);
    CHECK(d < g.nstep);
    gn_exec_describe(&p, &g, d, buf, sizeof buf);
    CHECK(strcmp(buf, "dark") == 0);
    CHECK_MSG(gn_exec_step(&rig.instr, &cfg.model, &p, &g, d, &sink, &e) == 0, "%s", e.msg);
    CHECK_MSG(n.dark == 7L * cfg.model.det.ngains, "%ld dark readings, %d ranges", n.dark,
              cfg.model.det.ngains);
    CHECK(n.primary == 0 && n.reference == 0);

    /* Home, then a track interrupted before its first batch delivers nothing. */
    size_t h = find_step(&g, GN_STEP_HOME);
    CHECK(h < g.nstep);
    CHECK_MSG(gn_exec_step(&rig.instr, &cfg.model, &p, &g, h, &sink, &e) == 0, "%s", e.msg);
    size_t t = find_step(&g, GN_STEP_TRACK);
    CHECK(t < g.nstep);
    gn_exec_describe(&p, &g, t, buf, sizeof buf);
    snprintf(want, sizeof want, "track %zu/%zu of 30,0 r", g.step[t].track + 1,
             g.scan[g.step[t].scan].scan.ntrack);
    CHECK_MSG(strcmp(buf, want) == 0, "%s", buf);
    n.stop_after = 0, n.stops = 0;
    int rc = gn_exec_step(&rig.instr, &cfg.model, &p, &g, t, &sink, &e);
    CHECK_MSG(rc == GN_ECANCELED && n.primary == 0, "rc %d, %ld readings: %s", rc, n.primary,
              e.msg);
    gn_err_clear(&e);
    n.stop_after = -1;

    /* A dark whose readings nobody takes, and one stopped at its first batch. */
    n.dark = 0;
    sink.dark = NULL;
    CHECK_MSG(gn_exec_step(&rig.instr, &cfg.model, &p, &g, d, &sink, &e) == 0, "%s", e.msg);
    CHECK(n.dark == 0);
    sink.dark = on_dark;
    n.stop_after = 0, n.stops = 0;
    CHECK(gn_exec_step(&rig.instr, &cfg.model, &p, &g, d, &sink, &e) == GN_ECANCELED);
    CHECK_MSG(strcmp(e.msg, "step interrupted") == 0, "%s", e.msg);
    CHECK(n.dark == 0);
    gn_err_clear(&e);
    n.stop_after = -1;
    /* A reference (the beam scan): readings into the reference sink only; stopped, none. */
    size_t rf = find_step(&g, GN_STEP_REFERENCE);
    CHECK(rf < g.nstep);
    n.primary = n.dark = n.reference = 0;
    CHECK_MSG(gn_exec_step(&rig.instr, &cfg.model, &p, &g, rf, &sink, &e) == 0, "%s", e.msg);
    CHECK(n.reference > 0 && n.primary == 0 && n.dark == 0);
    long ref_n = n.reference;
    n.reference = 0;
    n.stop_after = 0, n.stops = 0;
    CHECK(gn_exec_step(&rig.instr, &cfg.model, &p, &g, rf, &sink, &e) == GN_ECANCELED);
    CHECK_MSG(strcmp(e.msg, "step interrupted") == 0, "%s", e.msg);
    CHECK(n.reference == 0);
    gn_err_clear(&e);
    n.stop_after = -1;
    /* The same reference again: the same number of readings (the scan is fixed). */
    CHECK(gn_exec_step(&rig.instr, &cfg.model, &p, &g, rf, &sink, &e) == 0 && n.reference == ref_n);
    /* A whole track with nobody taking its readings. */
    sink.primary = NULL;
    CHECK_MSG(gn_exec_step(&rig.instr, &cfg.model, &p, &g, t, &sink, &e) == 0, "%s", e.msg);
    CHECK(n.primary == 0);
    sink.primary = on_primary;

    /* An unknown step kind. */
    gn_step_kind kind = g.step[0].kind;
    g.step[0].kind = (gn_step_kind)42;
    CHECK(gn_exec_step(&rig.instr, &cfg.model, &p, &g, 0, &sink, &e) == GN_EINVAL);
    CHECK_MSG(strcmp(e.msg, "step 0: unknown kind 42") == 0, "%s", e.msg);
    g.step[0].kind = kind;

    gn_sim_rig_close(&rig);
    gn_clock_free(clk);

    /* A lamp that warms in minutes: the warm-up still lasts the plan's 5000 s. */
    gn_sim_config_default(&cfg);
    clk = gn_clock_virtual_new(0);
    CHECK(gn_sim_rig_open(&rig, &cfg, sample, clk, &e) == 0);
    t0 = gn_clock_now(clk);
    CHECK_MSG(gn_exec_step(&rig.instr, &cfg.model, &p, &g, w, &sink, &e) == 0, "%s", e.msg);
    took = gn_clock_now(clk) - t0;
    CHECK_MSG(took >= 5000 && took < 5002, "warm-up took %g s", took);
    gn_sim_rig_close(&rig);
    gn_clock_free(clk);
    gn_sim_sample_free(sample);
    gn_program_free(&g);
    gn_plan_free(&p);
    return check_done("test_exec");
}
