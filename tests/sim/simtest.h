/* simtest.h — shared set-up for the sim tests: a world on a virtual clock and its devices
 * opened through the sim registry and the gn_* wrappers, as the instrument opens them. */
#ifndef GN_SIMTEST_H
#define GN_SIMTEST_H

#include "check.h"
#include "sim.h"

#include <stdio.h>
#include <string.h>

typedef struct simtest {
    gn_clock *clk;
    gn_sim_world *w;
    gn_dev ax[GN_NAXES], src, sh, det, mon;
} simtest;

/* Open one device; opts is "key=value" pairs (NULL-terminated). Exits on failure. */
static inline void st_open(simtest *s, gn_dev *d, gn_dev_class cls, const char *name,
                           const char *drv, const char *const *kv)
{
    gn_dev_opt opts[16];
    size_t n = 0;
    char keys[16][48];
    for (; kv && kv[n] && n < 16; n++) {
        const char *eq = strchr(kv[n], '=');
        size_t kl = (size_t)(eq - kv[n]);
        snprintf(keys[n], sizeof keys[n], "%.*s", (int)kl, kv[n]);
        opts[n].key = keys[n];
        opts[n].value = eq + 1;
    }
    char where[96];
    snprintf(where, sizeof where, "test:[device.%s]", name);
    gn_dev_config c = {name, drv, opts, n, where};
    gn_err e;
    gn_err_clear(&e);
    if (gn_dev_open(d, gn_sim_registry(), cls, &c, s->clk, s->w, &e)) {
        fprintf(stderr, "open %s: %s\n", name, e.msg);
        exit(1);
    }
}

/* World from cfg (defaults if NULL) with all devices open; axes homed if home. */
static inline void st_init(simtest *s, const gn_sim_config *cfg, int home)
{
    memset(s, 0, sizeof *s);
    gn_sim_config def;
    if (!cfg) {
        gn_sim_config_default(&def);
        cfg = &def;
    }
    s->clk = gn_clock_virtual_new(0);
    gn_err e;
    gn_err_clear(&e);
    if (gn_sim_world_new(&s->w, cfg, s->clk, &e)) {
        fprintf(stderr, "world: %s\n", e.msg);
        exit(1);
    }
    for (int k = 0; k < GN_NAXES; k++)
        st_open(s, &s->ax[k], GN_DEV_AXIS, gn_axis_names[k], "sim-axis", NULL);
    st_open(s, &s->src, GN_DEV_SOURCE, "lamp", "sim-source", NULL);
    st_open(s, &s->sh, GN_DEV_SHUTTER, "shutter", "sim-shutter", NULL);
    st_open(s, &s->det, GN_DEV_DETECTOR, "det", "sim-detector", NULL);
    st_open(s, &s->mon, GN_DEV_MONITOR, "monitor", "sim-monitor", NULL);
    if (home) {
        double done = 0;
        for (int k = 0; k < GN_NAXES; k++) {
            gn_axis_status st;
            if (gn_axis_home(&s->ax[k], &e) || gn_axis_status_get(&s->ax[k], &st, &e)) {
                fprintf(stderr, "home %s: %s\n", gn_axis_names[k], e.msg);
                exit(1);
            }
            done = fmax(done, st.done_at);
        }
        gn_clock_sleep_until(s->clk, done);
    }
}

static inline void st_free(simtest *s)
{
    for (int k = 0; k < GN_NAXES; k++)
        gn_dev_close(&s->ax[k]);
    gn_dev_close(&s->src);
    gn_dev_close(&s->sh);
    gn_dev_close(&s->det);
    gn_dev_close(&s->mon);
    gn_sim_world_free(s->w);
    gn_clock_free(s->clk);
}

/* Move and wait for done_at; returns the wrapper's code. */
static inline int st_move_wait(simtest *s, int role, double target, gn_err *e)
{
    int rc = gn_axis_move(&s->ax[role], target, e);
    if (rc)
        return rc;
    gn_axis_status st;
    rc = gn_axis_status_get(&s->ax[role], &st, e);
    if (!rc)
        gn_clock_sleep_until(s->clk, st.done_at);
    return rc;
}

static inline int contains(const char *hay, const char *needle)
{
    return strstr(hay, needle) != NULL;
}

/* The number following key in msg, or NAN. */
static inline double num_after(const char *msg, const char *key)
{
    const char *p = strstr(msg, key);
    return p ? strtod(p + strlen(key), NULL) : NAN;
}

static inline int in_range(double x, double lo, double hi)
{
    return x >= lo && x <= hi;
}

#endif
