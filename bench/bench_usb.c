/* bench_usb.c — driver overhead of the USB head driver over the tunnel seam (TCP on
 * loopback to sim/wire_usb.c): µs per READ round trip (1 µs integration) and per
 * STREAM_READ block of 256 readings (1 MHz stream, always a full block waiting), beside
 * the same sim detector called in-process, so the difference is protocol + tunnel +
 * driver. Wall clock at speed 1. (READ over umockdev is not measured: a replay script
 * matches each frame's seq, so a loop would need thousands of scripted frames.)
 * usage: bench_usb [reads=2000] [blocks=500] */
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

static void die(const char *what, const gn_err *e)
{
    fprintf(stderr, "bench_usb: %s: %s\n", what, e->msg);
    exit(1);
}

int main(int argc, char **argv)
{
    int reads = argc > 1 ? atoi(argv[1]) : 2000;
    int blocks = argc > 2 ? atoi(argv[2]) : 500;
    if (reads < 1 || blocks < 1) {
        fprintf(stderr, "usage: bench_usb [reads >= 1] [blocks >= 1]\n");
        return 2;
    }
    gn_err e;
    gn_err_clear(&e);
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    gn_clock *clk = gn_clock_wall_new();
    gn_sim_sample *sample = gn_sim_sample_new();
    gn_wire *w;
    gn_wire_usb *u;
    if (gn_sim_sample_ready(sample, &e) || gn_wire_new(&w, &cfg, sample, clk, &e))
        die("hub", &e);
    if (gn_wire_usb_tcp(&u, w, "detector", "127.0.0.1", 0, &e))
        die("tunnel simulator", &e);
    char port[64];
    snprintf(port, sizeof port, "tcp:127.0.0.1:%d", gn_wire_usb_port(u));
    gn_dev_opt opts[1] = {{"port", port}};
    gn_dev_config dc = {"detector", "usb", opts, 1, "bench"};
    gn_dev d;
    if (gn_dev_open(&d, gn_drivers_registry(), GN_DEV_DETECTOR, &dc, clk, NULL, &e))
        die("open", &e);
    gn_dev *sim = gn_wire_device(w, "detector");

    /* READ: 1 µs integrations, fixed gain. */
    gn_detector_cfg rc = {0, 1e-6, 1e6};
    if (gn_detector_configure(&d, &rc, &e))
        die("configure", &e);
    gn_reading r;
    double t0 = wall();
    for (int k = 0; k < reads; k++)
        if (gn_detector_read(&d, &r, &e))
            die("read", &e);
    double us_read = (wall() - t0) / reads * 1e6;
    gn_wire_lock(w);
    t0 = wall();
    for (int k = 0; k < reads; k++)
        if (gn_detector_read(sim, &r, &e))
            die("sim read", &e);
    double us_read_sim = (wall() - t0) / reads * 1e6;
    gn_wire_unlock(w);

    /* STREAM_READ: a 1 MHz stream with a backlog of 1.5× what the loop collects, so every
     * block is full; first straight from the sim detector, then through the driver. */
    static gn_reading buf[256];
    size_t n = 0;
    double backlog = 1.5 * blocks * 256 / 1e6 + 0.01;
    gn_wire_lock(w);
    if (gn_detector_stream_start(sim, &e))
        die("sim stream_start", &e);
    gn_wire_unlock(w);
    gn_clock_sleep_until(clk, gn_clock_now(clk) + backlog);
    gn_wire_lock(w);
    t0 = wall();
    for (int k = 0; k < blocks; k++)
        if (gn_detector_stream_read(sim, buf, 256, &n, &e))
            die("sim stream_read", &e);
    double us_block_sim = (wall() - t0) / blocks * 1e6;
    if (gn_detector_stream_stop(sim, &e))
        die("sim stream_stop", &e);
    do /* drain what is left */
        if (gn_detector_stream_read(sim, buf, 256, &n, &e))
            die("sim stream_read", &e);
    while (n > 0);
    gn_wire_unlock(w);
    if (gn_detector_stream_start(&d, &e))
        die("stream_start", &e);
    gn_clock_sleep_until(clk, gn_clock_now(clk) + backlog);
    long long total = 0;
    t0 = wall();
    for (int k = 0; k < blocks; k++) {
        if (gn_detector_stream_read(&d, buf, 256, &n, &e))
            die("stream_read", &e);
        total += (long long)n;
    }
    double us_block = (wall() - t0) / blocks * 1e6;
    if (gn_detector_stream_stop(&d, &e))
        die("stream_stop", &e);
    printf("usb tunnel: READ round trip %.1f us (sim detector alone %.1f us, overhead %.1f us)\n",
           us_read, us_read_sim, us_read - us_read_sim);
    printf("usb tunnel: STREAM_READ of 256 %.1f us (%.1f readings/block; sim alone %.1f us, "
           "overhead %.1f us, %.3f us/reading)\n",
           us_block, (double)total / blocks, us_block_sim, us_block - us_block_sim,
           (us_block - us_block_sim) / 256);
    gn_dev_close(&d);
    gn_wire_usb_stop(u);
    gn_wire_free(w);
    gn_sim_sample_free(sample);
    gn_clock_free(clk);
    return 0;
}
