/* modbus_fixture.h — what the Modbus driver tests share: a wire hub (the default sim
 * instrument on a wall clock running SPEED times fast), Modbus servers in front of its
 * head axes, and clients opened through gn_dev_open from a gn_dev_config as goniod would.
 * The client runs on its own clock of the same speed (a different origin: the drivers
 * must not assume the hub's time). References are the hub world's ground truth. */
#ifndef GN_MODBUS_FIXTURE_H
#define GN_MODBUS_FIXTURE_H

#include "check.h"
#include "drivers.h"
#include "sim.h"

#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define SPEED 20.0

typedef struct fx {
    gn_clock *hub_clk, *cli_clk;
    gn_wire *w;
} fx;

static void fx_open(fx *f)
{
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    gn_err e;
    gn_err_clear(&e);
    f->hub_clk = gn_clock_wall_scaled_new(0, SPEED);
    f->cli_clk = gn_clock_wall_scaled_new(1000, SPEED);
    if (gn_wire_new(&f->w, &cfg, NULL, f->hub_clk, &e)) {
        fprintf(stderr, "hub: %s\n", e.msg);
        exit(1);
    }
}

static void fx_close(fx *f)
{
    gn_wire_free(f->w);
    gn_clock_free(f->hub_clk);
    gn_clock_free(f->cli_clk);
}

static inline void nap_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* Start a server for axis `device` (unit 1): TCP on an ephemeral port or RTU on a pty
 * published at a link in the build tree. *where gets the client's option value. */
static gn_wire_modbus *fx_server(fx *f, int rtu, const char *device, char *where, size_t cap)
{
    gn_wire_modbus *s = NULL;
    gn_err e;
    gn_err_clear(&e);
    int rc;
    if (rtu) {
        snprintf(where, cap, "%s/tests/modbus_%ld_%s", GN_BINARY_DIR, (long)getpid(), device);
        rc = gn_wire_modbus_rtu(&s, f->w, device, 1, where, &e);
    } else {
        rc = gn_wire_modbus_tcp(&s, f->w, device, 1, "127.0.0.1", 0, &e);
        if (!rc)
            snprintf(where, cap, "%d", gn_wire_modbus_port(s));
    }
    if (rc) {
        fprintf(stderr, "server %s: %s\n", device, e.msg);
        exit(1);
    }
    return s;
}

/* Open a client of server `where` with the given extra options (key, value pairs). */
static int fx_client(fx *f, gn_dev *d, int rtu, const char *name, const char *where,
                     const gn_dev_opt *extra, size_t nextra, gn_err *e)
{
    gn_dev_opt o[40];
    size_t n = 0;
    if (rtu) {
        o[n++] = (gn_dev_opt){"device", where};
    } else {
        o[n++] = (gn_dev_opt){"host", "127.0.0.1"};
        o[n++] = (gn_dev_opt){"port", where};
    }
    o[n++] = (gn_dev_opt){"timeout", "0.2"};
    for (size_t k = 0; k < nextra && n < 40; k++)
        o[n++] = extra[k];
    char sect[64];
    snprintf(sect, sizeof sect, "test.ini:[device.%s]", name);
    gn_dev_config c = {name, rtu ? "modbus-rtu" : "modbus-tcp", o, n, sect};
    gn_err_clear(e);
    return gn_dev_open(d, gn_drivers_registry(), GN_DEV_AXIS, &c, f->cli_clk, NULL, e);
}

/* Poll until the axis reports not moving (at most ~10 s of wall time). */
static inline int fx_wait_idle(gn_dev *d, gn_axis_status *st)
{
    gn_err e;
    for (int k = 0; k < 5000; k++) {
        gn_err_clear(&e);
        if (gn_axis_status_get(d, st, &e)) {
            fprintf(stderr, "wait: %s\n", e.msg);
            return -1;
        }
        if (!(st->flags & GN_AXIS_MOVING))
            return 0;
        nap_ms(2);
    }
    fprintf(stderr, "wait: %s still moving\n", d->name);
    return -1;
}

static inline double truth(fx *f, int role)
{
    gn_wire_lock(f->w);
    double p = gn_sim_axis_position(gn_wire_world(f->w), role, gn_clock_now(f->hub_clk));
    gn_wire_unlock(f->w);
    return p;
}

#endif
