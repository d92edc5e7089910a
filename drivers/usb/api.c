/* api.c — the "usb" detector driver: the USB photometer head (drivers/usb/README.md)
 * behind the gn_detector_ops table. One request/reply exchange per op over the seam
 * (seam_libusb.c, or seam_tunnel.c when port = tcp:HOST:PORT). Time stamps come from the
 * driver's gn_clock: a READ is stamped at the middle of its round trip (≈ mid
 * integration), stream readings at t0 + (tick + 0.5)/rate with t0 the middle of the
 * STREAM_START round trip. Unplug: a transfer that finds the device gone fails the op
 * with GN_EIO "unplugged"; the next op reopens it once (same ids / serial or tunnel
 * address), re-sends the last CONFIGURE and goes on if it is back.
 * Options: vid, pid (hex; default 1209:4711), serial, port (tcp:HOST:PORT selects the
 * tunnel), timeout (s per transfer beyond the integration time; default 1). */
#include "families.h"
#include "usb.h"
#include "usb_seam.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_RATE 1000.0 /* Hz, when configure asks for 0 */

typedef struct usb_det {
    gn_clock *clk;
    gn_usb_target tgt;
    double timeout;
    gn_usb_seam *seam; /* NULL while unplugged */
    unsigned seq;
    gn_usb_ident id;
    char usb_serial[64];
    gn_usb_config wire_cfg;
    int configured;
    double integ, rate; /* effective, s and Hz */
    int gain;
    int streaming;
    double t0;
    uint8_t out[GN_USB_REQ_HDR + 64];
    uint8_t in[GN_USB_FRAME_MAX];
} usb_det;

static const char *const opts_known[] = {"vid", "pid", "serial", "port", "timeout", NULL};

static int seam_open(usb_det *d, char *why, size_t wn)
{
    return d->tgt.tunnel ? gn_usb_seam_tunnel_open(&d->seam, &d->tgt, d->timeout, why, wn)
                         : gn_usb_seam_libusb_open(&d->seam, &d->tgt, why, wn);
}

static void unplug(usb_det *d)
{
    if (d->seam)
        d->seam->ops->close(d->seam);
    d->seam = NULL;
    d->streaming = 0;
}

static int exchange(usb_det *d, unsigned cmd, const uint8_t *pl, size_t len, double extra,
                    const uint8_t **rp, size_t *rlen, gn_err *e);

/* After an unplug: find the head again, once, and restore its configuration. */
static int replug(usb_det *d, gn_err *e)
{
    char why[256] = "";
    int rc = seam_open(d, why, sizeof why);
    if (rc != GN_USBS_OK)
        return gn_err_set(e, GN_EIO, "unplugged (reopen: %s)", why);
    if (d->configured) {
        uint8_t p[GN_USB_CONFIG_SIZE];
        size_t n = gn_usb_config_encode(p, &d->wire_cfg);
        const uint8_t *rp;
        size_t rl;
        if ((rc = exchange(d, GN_USB_CONFIGURE, p, n, 0, &rp, &rl, e)))
            return rc;
    }
    return 0;
}

/* One request/reply: seq advances, the reply must match (cmd, seq, length) and carry
 * status ok. *rp points into d->in. extra: s the head needs beyond the timeout. */
static int exchange(usb_det *d, unsigned cmd, const uint8_t *pl, size_t len, double extra,
                    const uint8_t **rp, size_t *rlen, gn_err *e)
{
    char nb[16], why[256] = "";
    const char *name = gn_usb_cmd_name(cmd, nb, sizeof nb);
    int rc;
    if (!d->seam && (rc = replug(d, e)))
        return rc;
    d->seq = (d->seq + 1) & 0xff;
    size_t n = gn_usb_req_build(d->out, sizeof d->out, cmd, d->seq, pl, len);
    if (!n)
        return gn_err_set(e, GN_EINVAL, "%s: request too long", name);
    rc = d->seam->ops->bulk_out(d->seam, GN_USB_EP_OUT, d->out, n, d->timeout, why, sizeof why);
    size_t got = 0;
    if (rc == GN_USBS_OK)
        rc = d->seam->ops->bulk_in(d->seam, GN_USB_EP_IN, d->in, sizeof d->in, &got,
                                   d->timeout + extra, why, sizeof why);
    if (rc == GN_USBS_GONE) {
        unplug(d);
        return gn_err_set(e, GN_EIO, "unplugged (%s: %s)", name, why);
    }
    if (rc == GN_USBS_TIMEOUT)
        return gn_err_set(e, GN_EIO, "%s: timeout: %s", name, why);
    if (rc != GN_USBS_OK)
        return gn_err_set(e, GN_EIO, "%s: %s", name, why);
    unsigned status;
    if (gn_usb_rep_parse(d->in, got, cmd, d->seq, &status, rp, rlen, why, sizeof why))
        return gn_err_set(e, GN_EFORMAT, "%s: %s", name, why);
    if (status != GN_USB_ST_OK) {
        int code = status == GN_USB_ST_RANGE   ? GN_ERANGE
                   : status == GN_USB_ST_STATE ? GN_ESTATE
                                               : GN_EIO;
        return gn_err_set(e, code, "%s: head status %u (%s)", name, status,
                          gn_usb_status_name(status));
    }
    return 0;
}

static int bad_payload(unsigned cmd, size_t len, gn_err *e)
{
    char nb[16];
    return gn_err_set(e, GN_EFORMAT, "%s: reply payload of %zu bytes is malformed",
                      gn_usb_cmd_name(cmd, nb, sizeof nb), len);
}

static unsigned to_flags(unsigned w)
{
    return ((w & GN_USB_F_SATURATED) ? GN_READ_SATURATED : 0) |
           ((w & GN_USB_F_RANGED) ? GN_READ_RANGED : 0);
}

static int usb_configure(void *dev, const gn_detector_cfg *c, gn_err *e)
{
    usb_det *d = dev;
    double rate = c->rate_hz > 0 ? c->rate_hz : DEFAULT_RATE;
    double integ = c->integ > 0 ? c->integ : 1.0 / rate;
    if (c->gain < -1 || c->gain > 127 || !(rate <= 4e6) || !(integ <= 4000))
        return gn_err_set(e, GN_ERANGE,
                          "gain %d (-1..127), rate %g Hz (<= 4e6), integration %g s (<= 4000)",
                          c->gain, rate, integ);
    gn_usb_config w = {c->gain, (uint32_t)llround(integ * 1e6), (uint32_t)llround(rate * 1e3)};
    if (w.integ_us == 0)
        w.integ_us = 1;
    uint8_t p[GN_USB_CONFIG_SIZE];
    size_t n = gn_usb_config_encode(p, &w);
    const uint8_t *rp;
    size_t rl;
    int rc = exchange(d, GN_USB_CONFIGURE, p, n, 0, &rp, &rl, e);
    if (rc)
        return rc;
    d->wire_cfg = w;
    d->configured = 1;
    d->integ = w.integ_us * 1e-6;
    d->rate = w.rate_mhz * 1e-3;
    d->gain = c->gain;
    return 0;
}

static int usb_read(void *dev, gn_reading *r, gn_err *e)
{
    usb_det *d = dev;
    const uint8_t *rp;
    size_t rl;
    double t1 = gn_clock_now(d->clk);
    int rc = exchange(d, GN_USB_READ, NULL, 0, d->integ, &rp, &rl, e);
    if (rc)
        return rc;
    double t2 = gn_clock_now(d->clk);
    gn_usb_sample s;
    if (gn_usb_read_decode(rp, rl, &s))
        return bad_payload(GN_USB_READ, rl, e);
    r->t = 0.5 * (t1 + t2);
    r->value = s.value;
    r->gain = s.gain;
    r->integ = d->integ;
    r->flags = to_flags(s.flags);
    for (int k = 0; k < 4; k++)
        r->ax[k] = NAN;
    r->monitor = NAN;
    return 0;
}

static int usb_stream_start(void *dev, gn_err *e)
{
    usb_det *d = dev;
    const uint8_t *rp;
    size_t rl;
    double t1 = gn_clock_now(d->clk);
    int rc = exchange(d, GN_USB_STREAM_START, NULL, 0, 0, &rp, &rl, e);
    if (rc)
        return rc;
    d->t0 = 0.5 * (t1 + gn_clock_now(d->clk));
    d->streaming = 1;
    return 0;
}

static int usb_stream_read(void *dev, gn_reading *buf, size_t cap, size_t *n, gn_err *e)
{
    usb_det *d = dev;
    *n = 0;
    gn_usb_sample s[GN_USB_STREAM_MAX];
    double rate = d->rate > 0 ? d->rate : DEFAULT_RATE;
    while (*n < cap) {
        size_t want = cap - *n < GN_USB_STREAM_MAX ? cap - *n : GN_USB_STREAM_MAX;
        uint8_t p[2];
        size_t pl = gn_usb_sreq_encode(p, (unsigned)want);
        const uint8_t *rp;
        size_t rl, got;
        int rc = exchange(d, GN_USB_STREAM_READ, p, pl, 0, &rp, &rl, e);
        if (rc)
            return rc;
        if (gn_usb_stream_decode(rp, rl, s, want, &got))
            return bad_payload(GN_USB_STREAM_READ, rl, e);
        for (size_t k = 0; k < got; k++) {
            gn_reading *r = &buf[*n + k];
            r->t = d->t0 + ((double)s[k].tick + 0.5) / rate;
            r->value = s[k].value;
            r->gain = s[k].gain;
            r->integ = d->integ;
            r->flags = to_flags(s[k].flags);
            for (int j = 0; j < 4; j++)
                r->ax[j] = NAN;
            r->monitor = NAN;
        }
        *n += got;
        if (got < want)
            break;
    }
    return 0;
}

static int usb_stream_stop(void *dev, gn_err *e)
{
    usb_det *d = dev;
    const uint8_t *rp;
    size_t rl;
    int rc = exchange(d, GN_USB_STREAM_STOP, NULL, 0, 0, &rp, &rl, e);
    if (rc == 0)
        d->streaming = 0;
    return rc;
}

static void usb_close(void *dev)
{
    usb_det *d = dev;
    if (!d)
        return;
    if (d->seam && d->streaming) { /* leave the head idle; errors do not matter now */
        gn_err e;
        gn_err_clear(&e);
        usb_stream_stop(d, &e);
    }
    unplug(d);
    free(d);
}

/* Hex id option ("1209", "0x1209") into *v; default when absent. */
static int opt_hex(const gn_dev_config *cfg, const char *key, int dflt, int *v, gn_err *e)
{
    const char *s = gn_dev_opt_get(cfg, key);
    *v = dflt;
    if (!s)
        return 0;
    char *end;
    unsigned long x = strtoul(s, &end, 16);
    if (end == s || *end || x > 0xffff)
        return gn_err_set(e, GN_EINVAL, "%s: %s = '%s': need a hex USB id (0000-ffff)",
                          cfg->where ? cfg->where : cfg->name, key, s);
    *v = (int)x;
    return 0;
}

static int parse_opts(const gn_dev_config *cfg, usb_det *d, gn_err *e)
{
    const char *where = cfg->where ? cfg->where : cfg->name;
    for (size_t k = 0; k < cfg->nopts; k++) {
        int ok = 0;
        for (int j = 0; opts_known[j]; j++)
            ok |= strcmp(cfg->opts[k].key, opts_known[j]) == 0;
        if (!ok)
            return gn_err_set(e, GN_EINVAL, "%s: unknown option '%s' for driver usb", where,
                              cfg->opts[k].key);
    }
    int rc;
    if ((rc = opt_hex(cfg, "vid", GN_USB_VID, &d->tgt.vid, e)) ||
        (rc = opt_hex(cfg, "pid", GN_USB_PID, &d->tgt.pid, e)) ||
        (rc = gn_dev_opt_double(cfg, "timeout", 1.0, &d->timeout, e)))
        return rc;
    if (!(d->timeout > 0 && d->timeout <= 600))
        return gn_err_set(e, GN_ERANGE, "%s: timeout = %g: need 0 < timeout <= 600 s", where,
                          d->timeout);
    const char *s = gn_dev_opt_get(cfg, "serial");
    if (s)
        snprintf(d->tgt.serial, sizeof d->tgt.serial, "%s", s);
    const char *p = gn_dev_opt_get(cfg, "port");
    if (p) {
        const char *colon = strrchr(p, ':');
        char *end = NULL;
        long port = colon ? strtol(colon + 1, &end, 10) : 0;
        size_t hl = colon ? (size_t)(colon - p) - 4 : 0;
        if (strncmp(p, "tcp:", 4) != 0 || !colon || colon < p + 4 || hl == 0 ||
            hl >= sizeof d->tgt.host || !end || *end || port <= 0 || port > 65535)
            return gn_err_set(e, GN_EINVAL,
                              "%s: port = '%s': need tcp:HOST:PORT (the USB tunnel); leave it "
                              "out for libusb",
                              where, p);
        d->tgt.tunnel = 1;
        memcpy(d->tgt.host, p + 4, hl);
        d->tgt.host[hl] = 0;
        d->tgt.port = (int)port;
    }
    return 0;
}

static int usb_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    (void)env;
    usb_det *d = calloc(1, sizeof *d);
    if (!d)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    d->clk = clk;
    d->rate = DEFAULT_RATE;
    int rc = parse_opts(cfg, d, e);
    if (rc) {
        free(d);
        return rc;
    }
    char why[256] = "";
    if (seam_open(d, why, sizeof why) != GN_USBS_OK) {
        free(d);
        return gn_err_set(e, GN_EIO, "%s", why);
    }
    snprintf(d->usb_serial, sizeof d->usb_serial, "%s", d->seam->serial);
    const uint8_t *rp;
    size_t rl;
    unsigned err;
    int streaming;
    if ((rc = exchange(d, GN_USB_IDENT, NULL, 0, 0, &rp, &rl, e)))
        goto fail;
    if (gn_usb_ident_decode(rp, rl, &d->id)) {
        rc = bad_payload(GN_USB_IDENT, rl, e);
        goto fail;
    }
    if ((rc = exchange(d, GN_USB_STATUS, NULL, 0, 0, &rp, &rl, e)))
        goto fail;
    if (gn_usb_status_decode(rp, rl, &err, &streaming)) {
        rc = bad_payload(GN_USB_STATUS, rl, e);
        goto fail;
    }
    if (streaming && (rc = usb_stream_stop(d, e))) /* left streaming by a previous session */
        goto fail;
    *dev = d;
    return 0;
fail:
    unplug(d);
    free(d);
    return rc;
}

void gn_usb_detector_ident(const gn_dev *dv, gn_usb_ident *id, char *usb_serial, size_t n)
{
    const usb_det *d = dv->dev;
    *id = d->id;
    snprintf(usb_serial, n, "%s", d->usb_serial);
}

static const gn_detector_ops usb_detector_ops = {
    .api_version = GN_DRV_API_VERSION,
    .configure = usb_configure,
    .read = usb_read,
    .stream_start = usb_stream_start,
    .stream_read = usb_stream_read,
    .stream_stop = usb_stream_stop,
    .close = usb_close,
};

const gn_driver gn_usb_detector_driver = {
    .name = "usb",
    .cls = GN_DEV_DETECTOR,
    .api_version = GN_DRV_API_VERSION,
    .open = usb_open,
    .ops = &usb_detector_ops,
};
