/* seam_tunnel.c — the USB seam over TCP to the tunnel simulator (sim/wire_usb.c), a
 * test/simulation transport in the spirit of usbip, much reduced: each bulk OUT is sent
 * as [u8 'O'][u8 ep][u16 len LE][data]; each bulk IN transfer is the next message
 * [u8 'I'][u8 ep][u16 len LE][data] the simulator sends. The bytes go through the common
 * TCP transport (gn_tr, drivers/transport*.c: connect, poll-bounded real-time timeouts);
 * the connection closing means unplugged. */
#include "drivers.h"
#include "usb_seam.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct tn_seam {
    gn_usb_seam base;
    gn_tr *tr;
    int broken; /* a desynchronising timeout or a bad header: the link counts as gone */
} tn_seam;

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Read exactly n bytes before deadline. GN_USBS_OK, _TIMEOUT (with *part bytes read), or
 * _GONE when the link is lost. */
static int read_all(tn_seam *t, uint8_t *buf, size_t n, double deadline, size_t *part,
                    char *why, size_t wn)
{
    size_t got = 0;
    while (got < n) {
        double left = deadline - mono();
        size_t k = 0;
        gn_err e;
        gn_err_clear(&e);
        if (left <= 0 || gn_tr_read(t->tr, buf + got, n - got, &k, left, &e)) {
            *part = got;
            if (left > 0 && gn_tr_lost(t->tr)) {
                snprintf(why, wn, "%s", e.msg);
                return GN_USBS_GONE;
            }
            return GN_USBS_TIMEOUT;
        }
        got += k;
    }
    *part = got;
    return GN_USBS_OK;
}

static int tn_out(gn_usb_seam *s, unsigned ep, const uint8_t *buf, size_t n, double timeout,
                  char *why, size_t wn)
{
    tn_seam *t = (tn_seam *)s;
    (void)timeout; /* the transport's own timeout bounds the write */
    if (t->broken || gn_tr_lost(t->tr)) {
        snprintf(why, wn, "tunnel: link lost after a broken transfer");
        return GN_USBS_GONE;
    }
    if (n > 4096) {
        snprintf(why, wn, "tunnel: bulk OUT of %zu bytes too long", n);
        return GN_USBS_FAIL;
    }
    /* Late messages from an earlier timed-out exchange would desynchronise: drop them. */
    gn_tr_flush_input(t->tr);
    uint8_t msg[4 + 4096];
    msg[0] = 'O';
    msg[1] = (uint8_t)ep;
    msg[2] = (uint8_t)(n & 0xff);
    msg[3] = (uint8_t)(n >> 8);
    memcpy(msg + 4, buf, n);
    gn_err e;
    gn_err_clear(&e);
    if (gn_tr_write(t->tr, msg, n + 4, &e)) {
        snprintf(why, wn, "tunnel: bulk OUT 0x%02x: %s", ep, e.msg);
        return gn_tr_lost(t->tr) ? GN_USBS_GONE : GN_USBS_TIMEOUT;
    }
    return GN_USBS_OK;
}

static int tn_in(gn_usb_seam *s, unsigned ep, uint8_t *buf, size_t cap, size_t *got, double timeout,
                 char *why, size_t wn)
{
    tn_seam *t = (tn_seam *)s;
    *got = 0;
    if (t->broken || gn_tr_lost(t->tr)) {
        snprintf(why, wn, "tunnel: link lost after a broken transfer");
        return GN_USBS_GONE;
    }
    double deadline = mono() + timeout;
    uint8_t h[4];
    size_t part = 0;
    int rc = read_all(t, h, 4, deadline, &part, why, wn);
    if (rc == GN_USBS_OK) {
        size_t len = (size_t)h[2] | (size_t)h[3] << 8;
        if (h[0] != 'I' || h[1] != (uint8_t)ep || len > cap) {
            snprintf(why, wn, "tunnel: bad message header %02x %02x len %zu", h[0], h[1], len);
            t->broken = 1;
            return GN_USBS_FAIL;
        }
        rc = read_all(t, buf, len, deadline, &part, why, wn);
        if (rc == GN_USBS_OK) {
            *got = len;
            return GN_USBS_OK;
        }
        part += 4;
    }
    if (rc == GN_USBS_TIMEOUT) {
        snprintf(why, wn, "bulk IN 0x%02x: no reply within %g s", ep, timeout);
        if (part) /* half a tunnel message: the stream is out of step */
            t->broken = 1;
        return GN_USBS_TIMEOUT;
    }
    snprintf(why, wn, "tunnel: bulk IN 0x%02x: connection closed", ep);
    return GN_USBS_GONE;
}

static void tn_close(gn_usb_seam *s)
{
    tn_seam *t = (tn_seam *)s;
    if (!t)
        return;
    gn_tr_close(t->tr);
    free(t);
}

static const gn_usb_seam_ops tn_ops = {tn_out, tn_in, tn_close};

int gn_usb_seam_tunnel_open(gn_usb_seam **out, const gn_usb_target *t, double timeout, char *why,
                            size_t wn)
{
    *out = NULL;
    gn_tr_cfg c;
    memset(&c, 0, sizeof c);
    c.kind = GN_TR_TCP;
    snprintf(c.host, sizeof c.host, "%s", t->host);
    c.port = t->port;
    c.timeout = timeout;
    c.retries = 0; /* the driver reopens after an unplug itself */
    tn_seam *s = calloc(1, sizeof *s);
    if (!s) {
        snprintf(why, wn, "out of memory");
        return GN_USBS_FAIL;
    }
    gn_err e;
    gn_err_clear(&e);
    int rc = gn_tr_open(&s->tr, &c, "tunnel", &e);
    if (rc) {
        free(s);
        snprintf(why, wn, "%s", e.msg);
        /* Nobody listening: the (simulated) head is unplugged. */
        return rc == GN_ENOTFOUND ? GN_USBS_GONE : GN_USBS_FAIL;
    }
    s->base.ops = &tn_ops;
    *out = &s->base;
    return GN_USBS_OK;
}
