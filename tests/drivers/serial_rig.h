/* serial_rig.h — what the serial driver tests share: a wire hub on a 20× scaled wall
 * clock (short lamp warm-up), a line simulator in front of one of its sim devices, and
 * a "serial" device opened through the real registry with port = tcp:127.0.0.1:PORT. */
#ifndef GN_TEST_SERIAL_RIG_H
#define GN_TEST_SERIAL_RIG_H

#include "check.h"
#include "drivers.h"
#include "sim.h"

#define RIG_SPEED 20.0

typedef struct rig {
    gn_clock *clk;
    gn_wire *w;
    gn_wire_line *line;
    gn_dev dev;
    char port[64];
} rig;

static inline gn_sim_world *rig_world(rig *r)
{
    return gn_wire_world(r->w);
}

/* Ground truth now, read under the hub's lock (the simulator threads change the world). */
static inline double rig_lamp(rig *r)
{
    gn_wire_lock(r->w);
    double v = gn_sim_lamp_output(gn_wire_world(r->w), gn_clock_now(r->clk));
    gn_wire_unlock(r->w);
    return v;
}

static inline double rig_transmission(rig *r)
{
    gn_wire_lock(r->w);
    double v = gn_sim_shutter_transmission(gn_wire_world(r->w), gn_clock_now(r->clk));
    gn_wire_unlock(r->w);
    return v;
}

/* The tests' simulator config: the defaults with a short lamp warm-up. */
static inline void rig_config(gn_sim_config *c)
{
    gn_sim_config_default(c);
    c->model.lamp.warmup_tau = 1.0; /* s: warm in a few simulated seconds */
}

/* Hub on config c + a line simulator for device `sim_dev` speaking protocol (0 on
 * success). */
static inline int rig_new_cfg(rig *r, const char *sim_dev, const char *protocol,
                              const gn_sim_config *cp)
{
    memset(r, 0, sizeof *r);
    gn_sim_config c = *cp;
    gn_err e;
    gn_err_clear(&e);
    r->clk = gn_clock_wall_scaled_new(0, RIG_SPEED);
    if (gn_wire_new(&r->w, &c, NULL, r->clk, &e) ||
        gn_wire_line_tcp(&r->line, r->w, sim_dev, protocol, "127.0.0.1", 0, &e)) {
        fprintf(stderr, "rig: %s\n", e.msg);
        return -1;
    }
    snprintf(r->port, sizeof r->port, "tcp:127.0.0.1:%d", gn_wire_line_port(r->line));
    return 0;
}

static inline int rig_new(rig *r, const char *sim_dev, const char *protocol)
{
    gn_sim_config c;
    rig_config(&c);
    return rig_new_cfg(r, sim_dev, protocol, &c);
}

/* Open the serial device name of class cls with port and extra "key", "value" pairs
 * (NULL-terminated); the error (if any) in e. */
static inline int rig_open(rig *r, gn_dev *d, gn_dev_class cls, const char *name, const char *port,
                           gn_err *e, const char *const *kv)
{
    gn_dev_opt o[16];
    size_t n = 0;
    o[n++] = (gn_dev_opt){"port", port};
    o[n++] = (gn_dev_opt){"timeout", "0.2"};
    for (size_t k = 0; kv && kv[k] && n < 16; k += 2)
        o[n++] = (gn_dev_opt){kv[k], kv[k + 1]};
    char where[64];
    snprintf(where, sizeof where, "test:[device.%s]", name);
    gn_dev_config dc = {.name = name, .driver = "serial", .opts = o, .nopts = n, .where = where};
    gn_err_clear(e);
    return gn_dev_open(d, gn_drivers_registry(), cls, &dc, r->clk, NULL, e);
}

static inline void rig_sleep(rig *r, double dt)
{
    gn_clock_sleep_until(r->clk, gn_clock_now(r->clk) + dt);
}

static inline void rig_free(rig *r)
{
    gn_dev_close(&r->dev);
    gn_wire_line_stop(r->line);
    gn_wire_free(r->w);
    gn_clock_free(r->clk);
}

#endif
