/* dev_lockin.c — the "serial" detector and monitor: an SR830-style lock-in (protocol
 * sr830, README.md). Gain index = SENS index (−1: auto-range on the LIAS? overload bits,
 * stepping to less sensitive ranges), integration time → OFLT, streaming rate → SRAT.
 * Stop-and-go waits integ on the driver's clock then reads OUTP? 3 (R); streaming uses
 * the instrument's buffer (REST, STRT, SPTS?, TRCA?, PAUS) and stamps reading k at
 * t0 + (k + 0.5)/rate, t0 the clock time STRT was sent. After stream_stop (PAUS) the
 * points buffered up to the stop can still be collected. */
#include "serial_int.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BLOCK 256       /* buffered points per TRCA? */
#define MAX_AUTORANGE 8 /* range steps one auto-ranged read may take */

typedef struct lockin {
    gn_serd s;
    gn_detector_cfg cfg;
    int sens;    /* current SENS index */
    double rate; /* actual buffer rate of the SRAT index */
    int streaming;
    int drainable; /* a stream exists (running, or stopped and not yet collected) */
    double t0;     /* clock time of STRT */
    long taken;    /* buffered points already collected */
    char buf[BLOCK * 24 + 64];
} lockin;

static int set_index(lockin *d, const char *hdr, int i, gn_err *e)
{
    char cmd[32], reply[96];
    long got;
    snprintf(cmd, sizeof cmd, "%s %d", hdr, i);
    int rc = gn_serd_send(&d->s, cmd, e);
    if (rc)
        return rc;
    char q[16];
    snprintf(q, sizeof q, "%s?", hdr);
    if ((rc = gn_serd_query(&d->s, q, reply, sizeof reply, e)))
        return rc;
    if (strncmp(reply, "ERR", 3) == 0) {
        /* The refusal arrived after the query's flush: the query's own reply follows. */
        char rest[32];
        gn_tr_read_line(d->s.tr, rest, sizeof rest, NULL);
        return gn_err_set(e, GN_ERANGE, "'%s': refused (%s)", cmd, reply);
    }
    if (gn_serp_int(reply, &got))
        return gn_err_set(e, GN_EFORMAT, "'%s': unexpected reply '%s'", q, reply);
    if (got != i)
        return gn_err_set(e, GN_ERANGE, "'%s': not accepted (%s says %ld)", cmd, q, got);
    return 0;
}

static int li_configure(void *dev, const gn_detector_cfg *c, gn_err *e)
{
    lockin *d = dev;
    if (d->streaming)
        return gn_err_set(e, GN_ESTATE, "streaming: stop the stream before configuring");
    if (c->gain < -1 || !(c->integ >= 0) || !(c->rate_hz >= 0))
        return gn_err_set(e, GN_ERANGE, "gain %d, integ %g s, rate %g Hz: out of range", c->gain,
                          c->integ, c->rate_hz);
    int rc;
    if (c->gain >= 0 && (rc = set_index(d, "SENS", c->gain, e)))
        return rc;
    if (c->gain >= 0)
        d->sens = c->gain;
    double rate = c->rate_hz > 0 ? c->rate_hz : 64;
    int srat = gn_serp_sr830_srat(rate);
    double integ = c->integ > 0 ? c->integ : 1.0 / gn_serp_sr830_rate(srat);
    if ((rc = set_index(d, "OFLT", gn_serp_sr830_oflt(integ), e)) ||
        (rc = set_index(d, "SRAT", srat, e)))
        return rc;
    d->cfg = *c;
    d->cfg.integ = integ;
    d->cfg.rate_hz = rate;
    d->rate = gn_serp_sr830_rate(srat);
    return 0;
}

static int overload(lockin *d, int *ovl, gn_err *e)
{
    long bits;
    char reply[32];
    int rc = gn_serd_query(&d->s, "LIAS?", reply, sizeof reply, e);
    if (rc)
        return rc;
    if (gn_serp_int(reply, &bits) || bits < 0 || bits > 255)
        return gn_err_set(e, GN_EFORMAT, "'LIAS?': unexpected reply '%s'", reply);
    *ovl = (bits & GN_SERP_LIAS_OVERLOAD) != 0;
    return 0;
}

static int li_read(void *dev, gn_reading *r, gn_err *e)
{
    lockin *d = dev;
    if (d->streaming)
        return gn_err_set(e, GN_ESTATE, "streaming: stop the stream for stop-and-go reads");
    unsigned flags = 0;
    for (int step = 0;; step++) {
        double t0 = gn_clock_now(d->s.clk);
        gn_clock_sleep_until(d->s.clk, t0 + d->cfg.integ);
        double v;
        int ovl = 0, rc;
        if ((rc = gn_serd_number(&d->s, "OUTP? 3", &v, e)) || (rc = overload(d, &ovl, e)))
            return rc;
        if (ovl && d->cfg.gain < 0 && d->sens > 0 && step < MAX_AUTORANGE) {
            if ((rc = set_index(d, "SENS", d->sens - 1, e)))
                return rc;
            d->sens--;
            flags |= GN_READ_RANGED;
            continue;
        }
        r->t = t0 + 0.5 * d->cfg.integ;
        r->value = v;
        r->gain = d->sens;
        r->integ = d->cfg.integ;
        r->flags = flags | (ovl ? GN_READ_SATURATED : 0);
        return 0;
    }
}

static int li_stream_start(void *dev, gn_err *e)
{
    lockin *d = dev;
    if (d->streaming)
        return gn_err_set(e, GN_ESTATE, "already streaming");
    int rc;
    if ((rc = gn_serd_send(&d->s, "REST", e)) || (rc = gn_serd_send(&d->s, "STRT", e)))
        return rc;
    d->t0 = gn_clock_now(d->s.clk);
    d->taken = 0;
    d->streaming = d->drainable = 1;
    return 0;
}

static int li_stream_read(void *dev, gn_reading *out, size_t cap, size_t *n, gn_err *e)
{
    lockin *d = dev;
    *n = 0;
    if (!d->drainable)
        return gn_err_set(e, GN_ESTATE, "not streaming (stream_start first)");
    double pts;
    int rc = gn_serd_number(&d->s, "SPTS?", &pts, e);
    if (rc)
        return rc;
    if (!(pts >= 0) || pts != floor(pts) || pts > 1e7)
        return gn_err_set(e, GN_EFORMAT, "'SPTS?': unexpected count %g", pts);
    if ((long)pts < d->taken)
        return gn_err_set(e, GN_EIO,
                          "'SPTS?': buffer went back from %ld to %ld points "
                          "(reset behind our back)",
                          d->taken, (long)pts);
    if ((long)pts >= GN_SERP_SR830_BUFPTS && d->taken >= (long)pts && d->streaming)
        return gn_err_set(e, GN_EIO,
                          "'SPTS?': buffer full (%d points): the stream stopped "
                          "filling, later readings are lost",
                          GN_SERP_SR830_BUFPTS);
    size_t got = 0;
    double v[BLOCK];
    while (got < cap && d->taken < (long)pts) {
        long want = (long)pts - d->taken;
        if (want > BLOCK)
            want = BLOCK;
        if ((long)(cap - got) < want)
            want = (long)(cap - got);
        char cmd[64];
        size_t m;
        snprintf(cmd, sizeof cmd, "TRCA? 1,%ld,%ld", d->taken, want);
        if ((rc = gn_serd_query(&d->s, cmd, d->buf, sizeof d->buf, e)))
            return rc;
        if (gn_serp_sr830_values(d->buf, v, BLOCK, &m) || (long)m != want)
            return gn_err_set(e, GN_EFORMAT, "'%s': expected %ld values, got '%.40s%s'", cmd, want,
                              d->buf, strlen(d->buf) > 40 ? "..." : "");
        for (size_t k = 0; k < m; k++, got++) {
            gn_reading *r = &out[got];
            memset(r, 0, sizeof *r);
            r->t = d->t0 + ((double)(d->taken + (long)k) + 0.5) / d->rate;
            r->value = v[k];
            r->gain = d->sens;
            r->integ = 1.0 / d->rate;
            r->monitor = NAN;
        }
        d->taken += (long)m;
    }
    if (got) { /* the buffer carries no per-point status: the overload bit flags the batch */
        int ovl = 0;
        if ((rc = overload(d, &ovl, e)))
            return rc;
        for (size_t k = 0; ovl && k < got; k++)
            out[k].flags |= GN_READ_SATURATED;
    }
    *n = got;
    return 0;
}

static int li_stream_stop(void *dev, gn_err *e)
{
    lockin *d = dev;
    d->streaming = 0;
    return gn_serd_send(&d->s, "PAUS", e);
}

static void li_close(void *dev)
{
    lockin *d = dev;
    if (!d)
        return;
    gn_serd_close(&d->s);
    free(d);
}

/* Open and identify the lock-in; learn the current SENS index. */
static int open_common(lockin *d, const gn_dev_config *cfg, gn_clock *clk, gn_err *e)
{
    int rc = gn_serd_open(&d->s, cfg, clk, "sr830", NULL, e);
    char reply[200];
    long sens;
    if (!rc)
        rc = gn_serd_query(&d->s, "*IDN?", reply, sizeof reply, e);
    if (!rc)
        rc = gn_serd_query(&d->s, "SENS?", reply, sizeof reply, e);
    if (!rc && gn_serp_int(reply, &sens))
        rc = gn_err_set(e, GN_EFORMAT, "'SENS?': unexpected reply '%s'", reply);
    if (!rc) {
        d->sens = (int)sens;
        d->cfg = (gn_detector_cfg){-1, 0.1, 64};
        d->rate = 64;
    }
    return rc;
}

int gn_serd_lockin_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    (void)env;
    lockin *d = calloc(1, sizeof *d);
    if (!d)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    int rc = open_common(d, cfg, clk, e);
    if (rc) {
        li_close(d);
        return rc;
    }
    *dev = d;
    return 0;
}

static int mon_read(void *dev, double *value, gn_err *e)
{
    lockin *d = dev;
    return gn_serd_number(&d->s, "OUTP? 3", value, e);
}

int gn_serd_monitor_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    return gn_serd_lockin_open(cfg, clk, env, dev, e);
}

const gn_detector_ops gn_serd_lockin_ops = {
    .api_version = GN_DRV_API_VERSION,
    .configure = li_configure,
    .read = li_read,
    .stream_start = li_stream_start,
    .stream_read = li_stream_read,
    .stream_stop = li_stream_stop,
    .close = li_close,
};

const gn_monitor_ops gn_serd_monitor_ops = {
    .api_version = GN_DRV_API_VERSION,
    .read = mon_read,
    .close = li_close,
};
