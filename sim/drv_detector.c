/* drv_detector.c — the "sim-detector" driver: a photodiode head with gain ranges (signal
 * and noise model in signal.c). read() integrates from now, blocking the clock for integ,
 * and stamps the mid time. Streaming delivers readings at t = k / rate_hz (k integer) for
 * every t ≤ now since the last call, at most cap at a time, the rest kept; readings are
 * computed lazily when collected, except that before any world change the readings due
 * so far are computed into a buffer (world.c hook), so each reading sees the axes, lamp,
 * shutter and sample as they were at its own time. After stream_stop the readings up to
 * the stop can still be collected. Options override [detector] for this head: scale
 * dark_offset shot rate_hz, and timeout. */
#include "drv_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_PENDING ((size_t)1 << 20) /* 17 min at 1 kHz; beyond, readings are lost */

typedef struct pending {
    double t, value;
    int gain;
    unsigned flags;
} pending;

typedef struct sim_det {
    gn_sim_world *w;
    char name[GN_SIMI_NAME];
    gn_sim_detector_cfg dc;
    gn_detector_model dm; /* ranges and rate of this head */
    double timeout;
    gn_detector_cfg cfg; /* gain (-1 auto), integ, rate_hz as configured */
    int cur_gain;        /* the range of the last reading (auto-range memory) */
    int s_on, streaming; /* s_on: a stream exists (running, or stopped and not drained) */
    double s_rate, s_integ, t_stop;
    int s_gain;
    int64_t next_k;
    pending *buf;
    size_t head, count, cap, lost;
} sim_det;

static const char *const det_opts[] = {"scale", "dark_offset", "shot", "rate_hz", "timeout", NULL};

/* One reading at mid time t. */
static void take(sim_det *d, double t, double integ, int gain, gn_reading *r)
{
    gn_sim_world *w = d->w;
    double lamp = gn_simi_lamp_sample(w, t);
    gn_simi_read_in in = {d->dc.scale * gn_simi_signal(w, t, lamp), integ, gain};
    if (gn_simi_fault_fire(w, d->name, GN_SIMI_F(GN_FAULT_SATURATE), t) == GN_FAULT_SATURATE)
        in.signal = 10 * d->dm.full_scale[0]; /* beyond every range */
    gn_simi_electronics(w, &d->dm, &d->dc, &in, &d->cur_gain, r);
    r->t = t;
}

static double t_of(const sim_det *d, int64_t k)
{
    return (double)k / d->s_rate;
}

/* Stream readings are due up to min(now, stop). */
static int due(const sim_det *d, double now)
{
    double lim = d->streaming ? now : fmin(now, d->t_stop);
    return d->s_on && t_of(d, d->next_k) <= lim;
}

static void to_pending(sim_det *d, const gn_reading *r)
{
    if (d->head > 0 && d->head == d->count) /* drained: start over */
        d->head = d->count = 0;
    if (d->count == d->cap) {
        if (d->head > 0) {
            memmove(d->buf, d->buf + d->head, (d->count - d->head) * sizeof *d->buf);
            d->count -= d->head;
            d->head = 0;
        }
        if (d->count == d->cap) {
            size_t nc = d->cap ? 2 * d->cap : 4096;
            pending *nb = nc <= MAX_PENDING ? realloc(d->buf, nc * sizeof *nb) : NULL;
            if (!nb) {
                d->lost++;
                return;
            }
            d->buf = nb;
            d->cap = nc;
        }
    }
    d->buf[d->count++] = (pending){r->t, r->value, r->gain, r->flags};
}

/* World hook: compute the readings due so far before the world changes. */
static void catch_up(void *dev)
{
    sim_det *d = dev;
    double now = gn_clock_now(d->w->clk);
    while (due(d, now)) {
        gn_reading r;
        take(d, t_of(d, d->next_k), d->s_integ, d->s_gain, &r);
        d->next_k++;
        to_pending(d, &r);
    }
}

static int link(sim_det *d, gn_err *e)
{
    int gone;
    int rc = gn_simi_fault_link(d->w, d->name, GN_SIMI_F_LINK, d->timeout, &gone, e);
    if (gone && d->streaming) { /* the head stops acquiring with its link */
        d->streaming = 0;
        d->t_stop = gn_clock_now(d->w->clk);
    }
    return rc;
}

static int det_configure(void *dev, const gn_detector_cfg *c, gn_err *e)
{
    sim_det *d = dev;
    int rc = link(d, e);
    if (rc)
        return rc;
    if (d->streaming)
        return gn_err_set(e, GN_ESTATE, "streaming: stop the stream before configuring");
    if (c->gain < -1 || c->gain >= d->dm.ngains)
        return gn_err_set(e, GN_ERANGE, "gain %d: ranges are 0..%d, or -1 for auto", c->gain,
                          d->dm.ngains - 1);
    if (!(c->rate_hz >= 0 && c->rate_hz <= 1e6))
        return gn_err_set(e, GN_ERANGE, "rate %g Hz outside [0, 1e6] (0: default %g Hz)",
                          c->rate_hz, d->dm.rate_hz);
    if (!(c->integ >= 0 && c->integ <= 3600))
        return gn_err_set(e, GN_ERANGE, "integration time %g s outside [0, 3600] (0: 1/rate)",
                          c->integ);
    d->cfg.gain = c->gain;
    d->cfg.rate_hz = c->rate_hz > 0 ? c->rate_hz : d->dm.rate_hz;
    d->cfg.integ = c->integ > 0 ? c->integ : 1.0 / d->cfg.rate_hz;
    if (c->gain >= 0)
        d->cur_gain = c->gain;
    return 0;
}

static int det_read(void *dev, gn_reading *r, gn_err *e)
{
    sim_det *d = dev;
    int rc = link(d, e);
    if (rc)
        return rc;
    if (d->streaming)
        return gn_err_set(e, GN_ESTATE, "streaming: stop the stream for stop-and-go reads");
    gn_clock *clk = d->w->clk;
    double t0 = gn_clock_now(clk);
    take(d, t0 + 0.5 * d->cfg.integ, d->cfg.integ, d->cfg.gain, r);
    gn_clock_sleep_until(clk, t0 + d->cfg.integ);
    return 0;
}

static int det_stream_start(void *dev, gn_err *e)
{
    sim_det *d = dev;
    int rc = link(d, e);
    if (rc)
        return rc;
    if (d->streaming)
        return gn_err_set(e, GN_ESTATE, "already streaming");
    if (d->cfg.integ > (1 + 1e-9) / d->cfg.rate_hz)
        return gn_err_set(e, GN_EINVAL,
                          "integration time %g s is longer than the stream period %g s",
                          d->cfg.integ, 1.0 / d->cfg.rate_hz);
    d->s_rate = d->cfg.rate_hz;
    d->s_integ = d->cfg.integ;
    d->s_gain = d->cfg.gain;
    double now = gn_clock_now(d->w->clk);
    int64_t k = (int64_t)ceil(now * d->s_rate);
    while (t_of(d, k - 1) >= now)
        k--;
    while (t_of(d, k) < now)
        k++;
    d->next_k = k;
    d->head = d->count = 0;
    d->lost = 0;
    d->s_on = d->streaming = 1;
    return 0;
}

static int det_stream_read(void *dev, gn_reading *buf, size_t cap, size_t *n, gn_err *e)
{
    sim_det *d = dev;
    *n = 0;
    int rc = link(d, e);
    if (rc)
        return rc;
    if (!d->s_on)
        return gn_err_set(e, GN_ESTATE, "not streaming (stream_start first)");
    if (d->lost) {
        size_t lost = d->lost;
        d->lost = 0;
        return gn_err_set(e, GN_EIO, "stream buffer overflow: %zu readings lost", lost);
    }
    size_t got = 0;
    for (; got < cap && d->head < d->count; got++, d->head++) {
        const pending *p = &d->buf[d->head];
        gn_reading *r = &buf[got];
        r->t = p->t;
        r->value = p->value;
        r->gain = p->gain;
        r->flags = p->flags;
        r->integ = d->s_integ;
        for (int k = 0; k < 4; k++)
            r->ax[k] = NAN;
        r->monitor = NAN;
    }
    double now = gn_clock_now(d->w->clk);
    for (; got < cap && d->head == d->count && due(d, now); got++, d->next_k++)
        take(d, t_of(d, d->next_k), d->s_integ, d->s_gain, &buf[got]);
    *n = got;
    return 0;
}

static int det_stream_stop(void *dev, gn_err *e)
{
    sim_det *d = dev;
    int rc = link(d, e);
    if (rc)
        return rc;
    if (d->streaming) {
        d->streaming = 0;
        d->t_stop = gn_clock_now(d->w->clk);
    }
    return 0;
}

static void det_close(void *dev)
{
    sim_det *d = dev;
    if (!d)
        return;
    gn_simi_world_del_det(d->w, d);
    free(d->buf);
    free(d);
}

static int det_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    gn_sim_world *w;
    int rc;
    if ((rc = gn_simi_open_world(cfg, clk, env, "sim-detector", &w, e)) ||
        (rc = gn_simi_opts_known(cfg, "sim-detector", det_opts, e)))
        return rc;
    gn_sim_detector_cfg dc = w->cfg.det;
    gn_detector_model dm = w->cfg.model.det;
    double timeout = 1.0;
    if ((rc = gn_simi_opt(cfg, "scale", &dc.scale, e)) ||
        (rc = gn_simi_opt(cfg, "dark_offset", &dc.dark_offset, e)) ||
        (rc = gn_simi_opt(cfg, "shot", &dc.shot, e)) ||
        (rc = gn_simi_opt(cfg, "rate_hz", &dm.rate_hz, e)) ||
        (rc = gn_simi_opt(cfg, "timeout", &timeout, e)))
        return rc;
    const char *where = cfg->where ? cfg->where : cfg->name;
    if (!(dc.scale > 0) || !(dc.shot >= 0) || !(dm.rate_hz > 0 && dm.rate_hz <= 1e6) ||
        !(timeout >= 0))
        return gn_err_set(e, GN_ERANGE,
                          "%s: need scale > 0, shot >= 0, 0 < rate_hz <= 1e6, timeout >= 0", where);
    sim_det *d = calloc(1, sizeof *d);
    if (!d)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    d->w = w;
    d->dc = dc;
    d->dm = dm;
    d->timeout = timeout;
    snprintf(d->name, sizeof d->name, "%s", cfg->name);
    d->cfg = (gn_detector_cfg){-1, 1.0 / dm.rate_hz, dm.rate_hz};
    if ((rc = gn_simi_world_add_det(w, d, catch_up, e))) {
        free(d);
        return rc;
    }
    *dev = d;
    return 0;
}

static const gn_detector_ops detector_ops = {
    .api_version = GN_DRV_API_VERSION,
    .configure = det_configure,
    .read = det_read,
    .stream_start = det_stream_start,
    .stream_read = det_stream_read,
    .stream_stop = det_stream_stop,
    .close = det_close,
};

const gn_driver gn_simi_drv_detector = {
    .name = "sim-detector",
    .cls = GN_DEV_DETECTOR,
    .api_version = GN_DRV_API_VERSION,
    .open = det_open,
    .ops = &detector_ops,
};
