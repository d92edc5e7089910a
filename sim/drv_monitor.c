/* drv_monitor.c — the "sim-monitor" driver: a reference photodiode at the lamp, before
 * the shutter. It reads scale · L(t) · (1 + N(0, noise)) with L the lamp output including
 * its per-reading noise, so it follows warm-up, drift and failure exactly as the detector
 * does. Options: scale (default 1), noise (relative rms, default 5e-4), timeout. */
#include "drv_common.h"

#include <stdio.h>
#include <stdlib.h>

typedef struct sim_monitor {
    gn_sim_world *w;
    char name[GN_SIMI_NAME];
    double scale, noise, timeout;
} sim_monitor;

static const char *const monitor_opts[] = {"scale", "noise", "timeout", NULL};

static int mon_read(void *dev, double *v, gn_err *e)
{
    sim_monitor *d = dev;
    int rc = gn_simi_fault_link(d->w, d->name, GN_SIMI_F_LINK, d->timeout, NULL, e);
    if (rc)
        return rc;
    double l = gn_simi_lamp_sample(d->w, gn_clock_now(d->w->clk));
    if (l > 0 && d->noise > 0)
        l *= 1 + d->noise * gn_simi_rng_gauss(&d->w->rng);
    *v = d->scale * l;
    return 0;
}

static void mon_close(void *dev)
{
    free(dev);
}

static int mon_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    gn_sim_world *w;
    int rc;
    if ((rc = gn_simi_open_world(cfg, clk, env, "sim-monitor", &w, e)) ||
        (rc = gn_simi_opts_known(cfg, "sim-monitor", monitor_opts, e)))
        return rc;
    double scale = 1, noise = 5e-4, timeout = 1;
    if ((rc = gn_simi_opt(cfg, "scale", &scale, e)) ||
        (rc = gn_simi_opt(cfg, "noise", &noise, e)) ||
        (rc = gn_simi_opt(cfg, "timeout", &timeout, e)))
        return rc;
    if (!(scale > 0) || !(noise >= 0 && noise < 0.5) || !(timeout >= 0))
        return gn_err_set(e, GN_ERANGE, "%s: need scale > 0, 0 <= noise < 0.5, timeout >= 0",
                          cfg->where ? cfg->where : cfg->name);
    sim_monitor *d = calloc(1, sizeof *d);
    if (!d)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    d->w = w;
    d->scale = scale;
    d->noise = noise;
    d->timeout = timeout;
    snprintf(d->name, sizeof d->name, "%s", cfg->name);
    *dev = d;
    return 0;
}

static const gn_monitor_ops monitor_ops = {
    .api_version = GN_DRV_API_VERSION,
    .read = mon_read,
    .close = mon_close,
};

const gn_driver gn_simi_drv_monitor = {
    .name = "sim-monitor",
    .cls = GN_DEV_MONITOR,
    .api_version = GN_DRV_API_VERSION,
    .open = mon_open,
    .ops = &monitor_ops,
};
