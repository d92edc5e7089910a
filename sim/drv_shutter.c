/* drv_shutter.c — the "sim-shutter" driver: the world's beam shutter (one per world).
 * set_open blocks on the clock for the stroke (shutter_time). Closing is the safe-state
 * command (no injected timeout or garbage); the shutter is normally closed, so when its
 * link goes it springs shut. Options: shutter_time, timeout. */
#include "drv_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct sim_shutter {
    gn_sim_world *w;
    char name[GN_SIMI_NAME];
    double timeout;
} sim_shutter;

static const char *const shutter_opts[] = {"shutter_time", "timeout", NULL};

static int link(sim_shutter *d, unsigned mask, gn_err *e)
{
    int gone;
    int rc = gn_simi_fault_link(d->w, d->name, mask, d->timeout, &gone, e);
    if (gone) {
        gn_simi_world_changing(d->w);
        gn_simi_shutter_set(&d->w->sh, 0, gn_clock_now(d->w->clk));
    }
    return rc;
}

static int sh_set_open(void *dev, int open, gn_err *e)
{
    sim_shutter *d = dev;
    int rc = link(d, open ? GN_SIMI_F_LINK : GN_SIMI_F(GN_FAULT_GONE), e);
    if (rc)
        return rc;
    gn_simi_world_changing(d->w);
    double done = gn_simi_shutter_set(&d->w->sh, open, gn_clock_now(d->w->clk));
    gn_clock_sleep_until(d->w->clk, done);
    return 0;
}

static int sh_state(void *dev, int *open, gn_err *e)
{
    sim_shutter *d = dev;
    int rc = link(d, GN_SIMI_F_LINK, e);
    if (rc)
        return rc;
    const gn_simi_shutter *s = &d->w->sh;
    *open = s->target && gn_simi_shutter_tr(s, gn_clock_now(d->w->clk)) >= 1;
    return 0;
}

static void sh_close(void *dev)
{
    sim_shutter *d = dev;
    if (!d)
        return;
    d->w->sh.dev[0] = '\0';
    free(d);
}

static int sh_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    gn_sim_world *w;
    int rc;
    if ((rc = gn_simi_open_world(cfg, clk, env, "sim-shutter", &w, e)) ||
        (rc = gn_simi_opts_known(cfg, "sim-shutter", shutter_opts, e)))
        return rc;
    double st = w->sh.time, timeout = 1.0;
    if ((rc = gn_simi_opt(cfg, "shutter_time", &st, e)) ||
        (rc = gn_simi_opt(cfg, "timeout", &timeout, e)))
        return rc;
    if (!(st >= 0) || !(timeout >= 0))
        return gn_err_set(e, GN_ERANGE, "%s: shutter_time and timeout must be >= 0",
                          cfg->where ? cfg->where : cfg->name);
    if ((rc = gn_simi_claim(w->sh.dev, "shutter", cfg->name, e)))
        return rc;
    sim_shutter *d = calloc(1, sizeof *d);
    if (!d) {
        w->sh.dev[0] = '\0';
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    }
    d->w = w;
    d->timeout = timeout;
    snprintf(d->name, sizeof d->name, "%s", cfg->name);
    w->sh.time = st;
    *dev = d;
    return 0;
}

static const gn_shutter_ops shutter_ops = {
    .api_version = GN_DRV_API_VERSION,
    .set_open = sh_set_open,
    .state = sh_state,
    .close = sh_close,
};

const gn_driver gn_simi_drv_shutter = {
    .name = "sim-shutter",
    .cls = GN_DEV_SHUTTER,
    .api_version = GN_DRV_API_VERSION,
    .open = sh_open,
    .ops = &shutter_ops,
};
