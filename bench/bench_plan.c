/* bench_plan.c — a realistic two-day plan through goniod's core on the virtual clock:
 * compile, sequence every step on the simulator, stream every sample into SQLite with
 * durable commits. Prints wall time, simulated time and samples.
 * usage: bench_plan [PLAN=etc/plans/two-day-transmitting.json] [DB (default: temp)] */
#include "daemon.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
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
