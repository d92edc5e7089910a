/* test_sim_seed.c — determinism: the same seed gives byte-identical reading sequences
 * (streamed, stop-and-go and monitor), also with two worlds driven in interleaved steps
 * in one process (no hidden shared state); a different seed gives different readings. */
#include "simtest.h"

#define NSTEPS 40
#define PER_STEP 64

/* One step of the scenario: a few moves, reads and stream collection; the values go to
 * out[0..PER_STEP). */
static void step(simtest *s, int k, double *out)
{
    gn_err e;
    gn_err_clear(&e);
    memset(out, 0, PER_STEP * sizeof *out);
    int j = 0;
    if (k == 0) {
        CHECK(gn_source_on(&s->src, 1, &e) == 0);
        CHECK(gn_shutter_open(&s->sh, 1, &e) == 0);
        CHECK(gn_detector_stream_start(&s->det, &e) == 0);
    }
    if (k % 10 == 1)
        CHECK(gn_axis_move(&s->ax[GN_AX_DET1], 30 + 5 * (k % 7), &e) == 0);
    gn_clock_sleep_until(s->clk, gn_clock_now(s->clk) + 0.1); /* 100 due, 40 taken */
    gn_reading buf[40];
    size_t n = 0;
    CHECK(gn_detector_stream_read(&s->det, buf, 40, &n, &e) == 0);
    for (size_t i = 0; i < n && j < PER_STEP - 8; i++) {
        out[j++] = buf[i].value;
        out[j++] = buf[i].t;
    }
    double m;
    CHECK(gn_monitor_read(&s->mon, &m, &e) == 0);
    out[PER_STEP - 1] = m;
    CHECK_MSG(e.code == 0, "step %d: %s", k, e.msg);
}

static void run_solo(uint64_t seed, double *out)
{
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    cfg.seed = seed;
    simtest s;
    st_init(&s, &cfg, 1);
    for (int k = 0; k < NSTEPS; k++)
        step(&s, k, out + k * PER_STEP);
    st_free(&s);
}

int main(void)
{
    static double a[NSTEPS * PER_STEP], b[NSTEPS * PER_STEP], c[NSTEPS * PER_STEP],
        i1[NSTEPS * PER_STEP], i2[NSTEPS * PER_STEP];
    run_solo(1, a);
    run_solo(1, b);
    run_solo(2, c);
    CHECK(memcmp(a, b, sizeof a) == 0);
    CHECK(memcmp(a, c, sizeof a) != 0);
    int differ = 0;
    for (int k = 0; k < NSTEPS * PER_STEP; k++)
        differ += a[k] != c[k];
    CHECK_MSG(differ > NSTEPS * 20, "only %d values differ", differ); /* times agree */

    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    simtest s1, s2;
    st_init(&s1, &cfg, 1);
    st_init(&s2, &cfg, 1);
    for (int k = 0; k < NSTEPS; k++) {
        step(&s1, k, i1 + k * PER_STEP);
        step(&s2, k, i2 + k * PER_STEP);
    }
    st_free(&s1);
    st_free(&s2);
    CHECK(memcmp(a, i1, sizeof a) == 0);
    CHECK(memcmp(a, i2, sizeof a) == 0);
    return check_done("test_sim_seed");
}
