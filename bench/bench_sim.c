/* bench_sim.c — simulator speed: one full standard scan (warm-up, homing, dark, both
 * hemispheres of one incident direction, tracks + peak patches) on the virtual clock,
 * readings counted but not written. Prints simulated seconds per wall second, for the
 * whole run and for the scanning alone.
 * usage: bench_sim [THETA_I=30] [repeats=3] */
#include "sim.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int count(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    (void)r, (void)e;
    *(long long *)ctx += (long long)n;
    return 0;
}

int main(int argc, char **argv)
{
    double theta = argc > 1 ? atof(argv[1]) : 30;
    int reps = argc > 2 ? atoi(argv[2]) : 3;
    double best_all = 0, best_scan = 0;
    long long readings = 0;
    double sim_all = 0, sim_scan = 0;
    for (int rep = 0; rep < reps; rep++) {
        gn_err e;
        gn_err_clear(&e);
        gn_sim_config cfg;
        gn_sim_config_default(&cfg);
        gn_scan_cfg sc;
        gn_scan_cfg_default(&sc);
        gn_sim_sample *sample = gn_sim_sample_new();
        gn_clock *clk = gn_clock_virtual_new(0);
        gn_sim_rig rig;
        double dark;
        gn_detector_cfg dc = {.gain = -1, .integ = 1e-3, .rate_hz = 1000};
        double w0 = wall();
        if (gn_sim_sample_ready(sample, &e) || gn_sim_rig_open(&rig, &cfg, sample, clk, &e)) {
            fprintf(stderr, "bench_sim: %s\n", e.msg);
            return 1;
        }
        int rc = gn_instr_prepare(&rig.instr, &dc, 200, &dark, &e);
        double t_scan0 = gn_clock_now(clk), w1 = wall();
        long long n = 0;
        for (int h = 0; h < 2 && !rc; h++) {
            gn_scan s;
            rc = gn_scan_build(&s, &sc, &cfg.model, theta, 0, h ? 't' : 'r', &e);
            if (!rc)
                rc = gn_scan_order(&s, cfg.model.axis, rig.instr.last, &e);
            if (!rc)
                rc = gn_instr_run_scan(&rig.instr, &cfg.model.reach, &s, count, &n, &e);
            gn_scan_free(&s);
        }
        double w2 = wall();
        if (rc) {
            fprintf(stderr, "bench_sim: %s\n", e.msg);
            return 1;
        }
        sim_all = gn_clock_now(clk);
        sim_scan = sim_all - t_scan0;
        readings = n;
        double r_all = sim_all / (w2 - w0), r_scan = sim_scan / (w2 - w1);
        if (r_all > best_all)
            best_all = r_all;
        if (r_scan > best_scan)
            best_scan = r_scan;
        gn_sim_rig_close(&rig);
        gn_sim_sample_free(sample);
        gn_clock_free(clk);
    }
    printf("bench_sim: standard scan at theta_i %.0f (r+t): %lld readings, %.1f simulated s "
           "(%.1f s scanning); best of %d: %.0f simulated s per wall s overall, %.0f while "
           "scanning (%.2f us per reading)\n",
           theta, readings, sim_all, sim_scan, reps, best_all, best_scan,
           1e6 * sim_scan / best_scan / (double)readings);
    return 0;
}
