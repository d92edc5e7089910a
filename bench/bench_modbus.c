/* bench_modbus.c — Modbus driver overhead: µs per status poll (one input-register read)
 * and per point-to-point move command (target write + command write) through the
 * modbus-tcp driver over loopback and the modbus-rtu driver over a pty, each against the
 * wire server (sim/wire_modbus.c) in front of a hub axis. The hub clock runs 10⁶ times
 * fast so every small move is over before the next command arrives.
 * usage: bench_modbus [N=2000] */
#include "sim.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int run(gn_wire *w, gn_clock *clk, int rtu, int n)
{
    gn_err e;
    gn_err_clear(&e);
    gn_wire_modbus *s;
    char where[128];
    int rc;
    if (rtu) {
        snprintf(where, sizeof where, "bench_modbus_%ld.pty", (long)getpid());
        rc = gn_wire_modbus_rtu(&s, w, "det_axis1", 1, where, &e);
    } else {
        rc = gn_wire_modbus_tcp(&s, w, "det_axis1", 1, "127.0.0.1", 0, &e);
        if (!rc)
            snprintf(where, sizeof where, "%d", gn_wire_modbus_port(s));
    }
    if (rc) {
        fprintf(stderr, "bench_modbus: server: %s\n", e.msg);
        return 1;
    }
    gn_dev_opt o[] = {
        {rtu ? "device" : "host", rtu ? where : "127.0.0.1"}, {"port", where}, {"timeout", "1"}};
    gn_dev_config c = {"det_axis1", rtu ? "modbus-rtu" : "modbus-tcp", o, rtu ? 2 : 3, "bench"};
    if (rtu)
        o[1] = o[2];
    gn_dev d;
    gn_axis_status st;
    if ((rc = gn_dev_open(&d, gn_drivers_registry(), GN_DEV_AXIS, &c, clk, NULL, &e)) ||
        (rc = gn_axis_home(&d, &e)))
        goto out;
    do {
        if ((rc = gn_axis_status_get(&d, &st, &e)))
            goto out;
    } while (st.flags & GN_AXIS_MOVING);
    unsigned long r0 = gn_wire_modbus_requests(s);
    double t0 = wall();
    for (int k = 0; k < n && !rc; k++)
        rc = gn_axis_status_get(&d, &st, &e);
    double t1 = wall();
    unsigned long r1 = gn_wire_modbus_requests(s);
    for (int k = 0; k < n && !rc; k++)
        rc = gn_axis_move(&d, k % 2 ? 180.0 : 180.5, &e);
    double t2 = wall();
    unsigned long r2 = gn_wire_modbus_requests(s);
    if (!rc)
        rc = gn_axis_status_get(&d, &st, &e);
    if (!rc && (st.flags & GN_AXIS_FAULT))
        rc = gn_err_set(&e, GN_EIO, "the controller refused a move (fault bit set)");
    if (!rc)
        printf("modbus-%s: %.1f us per status poll (%.1f requests), %.1f us per move_abs "
               "(%.1f requests), n = %d\n",
               rtu ? "rtu over pty" : "tcp over loopback", (t1 - t0) / n * 1e6,
               (double)(r1 - r0) / n, (t2 - t1) / n * 1e6, (double)(r2 - r1) / n, n);
out:
    if (rc)
        fprintf(stderr, "bench_modbus: %s\n", e.msg);
    gn_dev_close(&d);
    gn_wire_modbus_stop(s);
    return rc ? 1 : 0;
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 2000;
    if (n < 1)
        n = 1;
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    gn_clock *clk = gn_clock_wall_scaled_new(0, 1e6);
    gn_wire *w;
    gn_err e;
    gn_err_clear(&e);
    if (gn_wire_new(&w, &cfg, NULL, clk, &e)) {
        fprintf(stderr, "bench_modbus: %s\n", e.msg);
        return 1;
    }
    int rc = run(w, clk, 0, n) | run(w, clk, 1, n);
    gn_wire_free(w);
    gn_clock_free(clk);
    return rc;
}
