/* bench_record.c — what recording and replay cost per device call: µs per axis status
 * call on a sim axis (virtual clock) directly, through gn_record_wrap (building and
 * dumping the JSON, callback counting only), and from a replay device (parsing, matching,
 * decoding), and the same for a stream_read of 10 readings. Best of 3 rounds.
 * usage: bench_record [calls=20000] */
#include "sim.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct sink {
    gn_replay *rp; /* records are added here when set */
    long long n;
} sink;

static void on_rec(void *ctx, const gn_xrec *x)
{
    sink *s = ctx;
    s->n++;
    if (s->rp)
        gn_replay_add(s->rp, x, NULL);
}

static int open_sim(gn_dev *d, gn_sim_world *w, gn_clock *clk, gn_dev_class cls, const char *name,
                    const char *drv)
{
    gn_dev_config c = {name, drv, NULL, 0, "bench"};
    gn_err e;
    gn_err_clear(&e);
    if (gn_dev_open(d, gn_sim_registry(), cls, &c, clk, w, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    return 0;
}

/* µs per call of op over n calls on d (kind 0: axis status, 1: stream_read). */
static double run(gn_dev *d, int kind, long n, gn_clock *clk)
{
    gn_err e;
    gn_err_clear(&e);
    gn_axis_status st;
    gn_reading buf[16];
    size_t got;
    double t0 = wall();
    for (long k = 0; k < n; k++) {
        int rc;
        if (kind == 0) {
            rc = gn_axis_status_get(d, &st, &e);
        } else {
            gn_clock_sleep_until(clk, gn_clock_now(clk) + 0.1); /* 10 readings at 100 Hz */
            rc = gn_detector_stream_read(d, buf, 16, &got, &e);
        }
        if (rc) {
            fprintf(stderr, "call %ld: %s\n", k, e.msg);
            return -1;
        }
    }
    return (wall() - t0) / (double)n * 1e6;
}

/* One round of one op: direct, recorded, replayed. us[3] gets the figures. */
static int round_of(int kind, long n, double us[3])
{
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    gn_err e;
    gn_err_clear(&e);
    for (int mode = 0; mode < 3; mode++) {
        gn_clock *clk = gn_clock_virtual_new(0);
        gn_sim_world *w;
        if (gn_sim_world_new(&w, &cfg, clk, &e))
            return 1;
        gn_dev d;
        if (open_sim(&d, w, clk, kind ? GN_DEV_DETECTOR : GN_DEV_AXIS, kind ? "det" : "det_axis1",
                     kind ? "sim-detector" : "sim-axis"))
            return 1;
        sink s = {NULL, 0};
        if (kind) {
            gn_detector_cfg dc = {-1, 0.005, 100};
            gn_detector_configure(&d, &dc, &e);
            gn_detector_stream_start(&d, &e);
        }
        if (mode == 2) /* record into a transcript (not timed), then replay it */
            gn_replay_new(&s.rp, &e);
        if (mode >= 1)
            gn_record_wrap(&d, clk, on_rec, &s, &e);
        double t_start = gn_clock_now(clk);
        double t = run(&d, kind, n, clk);
        if (mode < 2)
            us[mode] = t;
        if (t < 0)
            return 1;
        gn_dev_close(&d);
        gn_sim_world_free(w);
        gn_clock_free(clk);
        if (mode == 2) { /* replay what was recorded, on a fresh clock at the same start */
            if (s.n != n)
                return 1;
            clk = gn_clock_virtual_new(t_start);
            gn_dev_config c = {kind ? "det" : "det_axis1", kind ? "replay-detector" : "replay-axis",
                               NULL, 0, "bench"};
            if (gn_dev_open(&d, gn_replay_registry(), kind ? GN_DEV_DETECTOR : GN_DEV_AXIS, &c, clk,
                            s.rp, &e))
                return 1;
            us[2] = run(&d, kind, n, clk);
            if (gn_replay_left(s.rp) != 0)
                return 1;
            gn_dev_close(&d);
            gn_replay_free(s.rp);
            gn_clock_free(clk);
        }
    }
    return us[0] < 0 || us[1] < 0 || us[2] < 0;
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 20000;
    const char *names[2] = {"axis status", "stream_read (10 readings)"};
    for (int kind = 0; kind < 2; kind++) {
        double best[3] = {1e30, 1e30, 1e30};
        for (int r = 0; r < 3; r++) {
            double us[3];
            if (round_of(kind, n, us)) {
                fprintf(stderr, "bench_record: %s round failed\n", names[kind]);
                return 1;
            }
            for (int k = 0; k < 3; k++)
                best[k] = us[k] < best[k] ? us[k] : best[k];
        }
        printf("%-26s direct %7.3f us/call, recorded %7.3f us/call (+%.3f), replayed %7.3f "
               "us/call\n",
               names[kind], best[0], best[1], best[1] - best[0], best[2]);
    }
    return 0;
}
