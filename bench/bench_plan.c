/* bench_plan.c — a realistic two-day plan through goniod's core on the virtual clock.
 * First the plan compiler alone (parse + compile against the built-in instrument, best
 * and mean of a few repeats, with the program digest and resume hash), then the whole
 * plan: compile, sequence every step on the simulator, stream every sample into SQLite
 * with durable commits. Prints wall time, simulated time and samples.
 * usage: bench_plan [--compile-only] [PLAN=etc/plans/two-day-transmitting.json]
 *                   [DB (default: temp)] */
#include "daemon.h"
#include "sim.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double wall(void)
{
    return clock_s(CLOCK_MONOTONIC);
}

/* Compile the plan `repeats` times; prints the figures. 0 ok, 1 on failure. */
static int bench_compile(const char *path, const char *text, size_t len, int repeats)
{
    gn_sim_config sc;
    gn_sim_config_default(&sc);
    double best = INFINITY, sum = 0, cpu_best = INFINITY;
    gn_program g;
    gn_err e;
    gn_err_clear(&e);
    for (int r = 0; r < repeats; r++) {
        gn_plan p;
        double t0 = wall(), c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
        if (gn_plan_parse(&p, text, len, path, &e) || gn_plan_compile(&p, &sc.model, &g, &e)) {
            fprintf(stderr, "bench_plan: %s\n", e.msg);
            return 1;
        }
        double dt = wall() - t0;
        best = fmin(best, dt), sum += dt;
        cpu_best = fmin(cpu_best, clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0);
        gn_plan_free(&p);
        if (r + 1 < repeats)
            gn_program_free(&g);
    }
    size_t nway = 0;
    for (size_t q = 0; q < g.nscan; q++)
        nway += g.scan[q].scan.nway;
    printf("bench_plan: compile %s: wall best %.3f s, mean %.3f s of %d (CPU best %.3f s); "
           "%zu steps, %zu scans, %zu waypoints, %lld samples, %.0f s estimated; "
           "digest %016llx, hash %s\n",
           path, best, sum / repeats, repeats, cpu_best, g.nstep, g.nscan, nway, g.samples,
           g.duration, (unsigned long long)gn_program_digest(&g), g.hash);
    gn_program_free(&g);
    return 0;
}

int main(int argc, char **argv)
{
    int compile_only = argc > 1 && strcmp(argv[1], "--compile-only") == 0;
    if (compile_only)
        argc--, argv++;
    const char *path = argc > 1 ? argv[1] : GN_SOURCE_DIR "/etc/plans/two-day-transmitting.json";
    char db[256];
    if (argc > 2)
        snprintf(db, sizeof db, "%s", argv[2]);
    else
        snprintf(db, sizeof db, "/tmp/gonio-bench-plan-%ld.db", (long)getpid());
    unlink(db);
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "bench_plan: cannot open %s\n", path);
        return 1;
    }
    static char text[1 << 20];
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    if (bench_compile(path, text, len, 3))
        return 1;
    if (compile_only)
        return 0;
    gn_err e;
    gn_err_clear(&e);
    gn_core_cfg cfg = {.db_path = db, .clock_virtual = 1, .commit_interval = 0.5,
                       .suspend_retry_s = 30, .max_retries = 3};
    gn_core *c;
    double w0 = wall();
    long long run;
    if (gn_core_open(&c, &cfg, &e) || gn_core_submit(c, text, len, NAN, &run, &e)) {
        fprintf(stderr, "bench_plan: %s\n", e.msg);
        return 1;
    }
    gn_core_status st;
    for (;;) {
        gn_core_status_get(c, &st);
        if (strcmp(st.state, GN_STATE_RUNNING) && strcmp(st.state, GN_STATE_IDLE))
            break;
        struct timespec ts = {0, 20000000};
        nanosleep(&ts, NULL);
    }
    double w1 = wall();
    gn_core_close(c);
    double w2 = wall();
    printf("bench_plan: %s: %s after %ld/%ld steps, %lld samples, %.0f simulated s "
           "(%.1f h) in %.1f s wall (%.1f s to close) = %.0f x real time, %.0f samples/s\n",
           path, st.state, st.step, st.steps, st.samples, st.clock, st.clock / 3600, w1 - w0,
           w2 - w1, st.clock / (w1 - w0), (double)st.samples / (w1 - w0));
    if (argc <= 2)
        bench_remove_db(db);
    return strcmp(st.state, GN_STATE_DONE) ? 1 : 0;
}
