/* drv_source.c — the "sim-source" driver: the world's lamp (one per world). On/off,
 * relative power setpoint (at or below the configured standby level: STANDBY), warm-up
 * and drift as in lamp.c, and lamp failure from a fault. Switching off and going to
 * standby are safe-state commands: injected timeouts and garbage never touch them. If the
 * controller link goes, the lamp supply keeps its last setting. Options override [lamp]:
 * warmup_tau warm_band drift_per_h noise standby, and timeout. */
#include "drv_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct sim_source {
    gn_sim_world *w;
    char name[GN_SIMI_NAME];
    double timeout;
} sim_source;

static const char *const source_opts[] = {"warmup_tau", "warm_band", "drift_per_h", "noise",
                                          "standby",    "timeout",   NULL};

/* Link check; for a non-safety op a lamp fault with probability < 1 may fire too. */
static int link(sim_source *d, int safe, gn_err *e)
{
    gn_sim_world *w = d->w;
    unsigned mask = safe ? GN_SIMI_F(GN_FAULT_GONE) : GN_SIMI_F_LINK;
    int rc = gn_simi_fault_link(w, d->name, mask, d->timeout, NULL, e);
    if (rc || safe)
        return rc;
    double now = gn_clock_now(w->clk);
    if (gn_simi_fault_fire(w, d->name, GN_SIMI_F(GN_FAULT_LAMP), now) == GN_FAULT_LAMP &&
        now < w->lamp.t_fail) {
        gn_simi_world_changing(w);
        w->lamp.t_fail = now;
    }
    return 0;
}

static int src_set_on(void *dev, int on, gn_err *e)
{
    sim_source *d = dev;
    int rc = link(d, !on, e);
    if (rc)
        return rc;
    gn_simi_world_changing(d->w);
    gn_simi_lamp_set_on(&d->w->lamp, on, gn_clock_now(d->w->clk));
    return 0;
}

static int src_set_power(void *dev, double p, gn_err *e)
{
    sim_source *d = dev;
    int rc = link(d, p > 0 && p <= d->w->lamp.m.standby, e);
    if (rc)
        return rc;
    if (!(p > 0 && p <= 1))
        return gn_err_set(e, GN_ERANGE, "power %g outside (0, 1]", p);
    gn_simi_world_changing(d->w);
    gn_simi_lamp_set_power(&d->w->lamp, p, gn_clock_now(d->w->clk));
    return 0;
}

static int src_status(void *dev, gn_source_status *st, gn_err *e)
{
    sim_source *d = dev;
    int rc = link(d, 0, e);
    if (rc)
        return rc;
    const gn_simi_lamp *l = &d->w->lamp;
    double now = gn_clock_now(d->w->clk);
    st->flags = gn_simi_lamp_flags(l, now);
    st->power = gn_simi_lamp_output(l, now);
    st->on_for = l->on ? now - l->t_on : 0;
    return 0;
}

static void src_close(void *dev)
{
    sim_source *d = dev;
    if (!d)
        return;
    d->w->lamp.dev[0] = '\0';
    free(d);
}

static int src_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    gn_sim_world *w;
    int rc;
    if ((rc = gn_simi_open_world(cfg, clk, env, "sim-source", &w, e)) ||
        (rc = gn_simi_opts_known(cfg, "sim-source", source_opts, e)))
        return rc;
    gn_sim_config *tmp = malloc(sizeof *tmp);
    if (!tmp)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    *tmp = w->cfg;
    gn_sim_lamp_cfg *c = &tmp->lamp;
    gn_lamp_model *m = &tmp->model.lamp;
    *c = w->lamp.cfg;
    *m = w->lamp.m;
    double timeout = 1.0;
    gn_err in;
    gn_err_clear(&in);
    if ((rc = gn_simi_opt(cfg, "warmup_tau", &m->warmup_tau, e)) ||
        (rc = gn_simi_opt(cfg, "warm_band", &m->warm_band, e)) ||
        (rc = gn_simi_opt(cfg, "drift_per_h", &c->drift_per_h, e)) ||
        (rc = gn_simi_opt(cfg, "noise", &c->noise, e)) ||
        (rc = gn_simi_opt(cfg, "standby", &m->standby, e)) ||
        (rc = gn_simi_opt(cfg, "timeout", &timeout, e)) || (rc = gn_sim_config_check(tmp, &in))) {
        if (in.code)
            gn_err_set(e, rc, "%s: %s", cfg->where ? cfg->where : cfg->name, in.msg);
        free(tmp);
        return rc;
    }
    gn_sim_lamp_cfg nc = *c;
    gn_lamp_model nm = *m;
    free(tmp);
    if (!(timeout >= 0))
        return gn_err_set(e, GN_ERANGE, "option timeout = %g: must be >= 0", timeout);
    if ((rc = gn_simi_claim(w->lamp.dev, "source", cfg->name, e)))
        return rc;
    sim_source *d = calloc(1, sizeof *d);
    if (!d) {
        w->lamp.dev[0] = '\0';
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    }
    d->w = w;
    d->timeout = timeout;
    snprintf(d->name, sizeof d->name, "%s", cfg->name);
    w->lamp.cfg = nc;
    w->lamp.m = nm;
    *dev = d;
    return 0;
}

static const gn_source_ops source_ops = {
    .api_version = GN_DRV_API_VERSION,
    .set_on = src_set_on,
    .set_power = src_set_power,
    .status = src_status,
    .close = src_close,
};

const gn_driver gn_simi_drv_source = {
    .name = "sim-source",
    .cls = GN_DEV_SOURCE,
    .api_version = GN_DRV_API_VERSION,
    .open = src_open,
    .ops = &source_ops,
};
