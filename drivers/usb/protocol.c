/* protocol.c — build and parse the USB head's little-endian frames and payloads
 * (protocol.h). Pure and bounded: every parser checks lengths before it reads. */
#include "protocol.h"

#include <stdio.h>
#include <string.h>

static void put16(uint8_t *p, unsigned v)
{
    p[0] = (uint8_t)(v & 0xff);
    p[1] = (uint8_t)((v >> 8) & 0xff);
}

static void put32(uint8_t *p, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        p[k] = (uint8_t)(v >> (8 * k));
}

static void putf64(uint8_t *p, double d)
{
    uint64_t v;
    memcpy(&v, &d, sizeof v);
    for (int k = 0; k < 8; k++)
        p[k] = (uint8_t)(v >> (8 * k));
}

static unsigned get16(const uint8_t *p)
{
    return (unsigned)p[0] | (unsigned)p[1] << 8;
}

static uint32_t get32(const uint8_t *p)
{
    uint32_t v = 0;
    for (int k = 3; k >= 0; k--)
        v = v << 8 | p[k];
    return v;
}

static double getf64(const uint8_t *p)
{
    uint64_t v = 0;
    for (int k = 7; k >= 0; k--)
        v = v << 8 | p[k];
    double d;
    memcpy(&d, &v, sizeof d);
    return d;
}

const char *gn_usb_cmd_name(unsigned cmd, char *buf, size_t n)
{
    static const char *const names[] = {NULL,           "IDENT",       "CONFIGURE",   "READ",
                                        "STREAM_START", "STREAM_READ", "STREAM_STOP", "STATUS"};
    if (cmd >= 1 && cmd <= 7)
        return names[cmd];
    snprintf(buf, n, "cmd 0x%02x", cmd & 0xffu);
    return buf;
}

const char *gn_usb_status_name(unsigned status)
{
    switch (status) {
    case GN_USB_ST_OK: return "ok";
    case GN_USB_ST_BADCMD: return "unknown command";
    case GN_USB_ST_BADLEN: return "bad payload length";
    case GN_USB_ST_RANGE: return "parameter out of range";
    case GN_USB_ST_STATE: return "not allowed in this state";
    case GN_USB_ST_FAULT: return "head fault";
    default: return "unknown status";
    }
}

size_t gn_usb_req_build(uint8_t *buf, size_t cap, unsigned cmd, unsigned seq,
                        const uint8_t *payload, size_t len)
{
    if (len > 0xffff || cap < GN_USB_REQ_HDR + len)
        return 0;
    buf[0] = (uint8_t)cmd;
    buf[1] = (uint8_t)seq;
    put16(buf + 2, (unsigned)len);
    if (len)
        memcpy(buf + GN_USB_REQ_HDR, payload, len);
    return GN_USB_REQ_HDR + len;
}

int gn_usb_req_parse(const uint8_t *buf, size_t n, unsigned *cmd, unsigned *seq,
                     const uint8_t **payload, size_t *len, char *why, size_t wn)
{
    if (n < GN_USB_REQ_HDR) {
        snprintf(why, wn, "short request frame: %zu bytes, header is %d", n, GN_USB_REQ_HDR);
        return -1;
    }
    size_t l = get16(buf + 2);
    if (l != n - GN_USB_REQ_HDR) {
        snprintf(why, wn, "request length field %zu, but %zu payload bytes", l, n - GN_USB_REQ_HDR);
        return -1;
    }
    *cmd = buf[0];
    *seq = buf[1];
    *payload = buf + GN_USB_REQ_HDR;
    *len = l;
    return 0;
}

size_t gn_usb_rep_build(uint8_t *buf, size_t cap, unsigned cmd, unsigned seq, unsigned status,
                        const uint8_t *payload, size_t len)
{
    if (len > 0xffff || cap < GN_USB_REP_HDR + len)
        return 0;
    buf[0] = (uint8_t)(cmd | 0x80);
    buf[1] = (uint8_t)seq;
    put16(buf + 2, status);
    put16(buf + 4, (unsigned)len);
    if (len)
        memcpy(buf + GN_USB_REP_HDR, payload, len);
    return GN_USB_REP_HDR + len;
}

int gn_usb_rep_parse(const uint8_t *buf, size_t n, unsigned cmd, unsigned seq, unsigned *status,
                     const uint8_t **payload, size_t *len, char *why, size_t wn)
{
    if (n < GN_USB_REP_HDR) {
        snprintf(why, wn, "short reply frame: %zu bytes, header is %d", n, GN_USB_REP_HDR);
        return -1;
    }
    if (buf[0] != (uint8_t)(cmd | 0x80)) {
        snprintf(why, wn, "reply command byte 0x%02x, expected 0x%02x", buf[0],
                 (cmd | 0x80) & 0xffu);
        return -1;
    }
    if (buf[1] != (uint8_t)seq) {
        snprintf(why, wn, "reply seq %u, expected %u", buf[1], seq & 0xffu);
        return -1;
    }
    size_t l = get16(buf + 4);
    if (l != n - GN_USB_REP_HDR) {
        snprintf(why, wn, "reply length field %zu, but %zu payload bytes", l, n - GN_USB_REP_HDR);
        return -1;
    }
    *status = get16(buf + 2);
    *payload = buf + GN_USB_REP_HDR;
    *len = l;
    return 0;
}

size_t gn_usb_ident_encode(uint8_t *p, const gn_usb_ident *id)
{
    memset(p, 0, 32);
    memcpy(p, id->model, strnlen(id->model, 16));
    memcpy(p + 16, id->serial, strnlen(id->serial, 16));
    put32(p + 32, id->firmware);
    return GN_USB_IDENT_SIZE;
}

int gn_usb_ident_decode(const uint8_t *p, size_t len, gn_usb_ident *id)
{
    if (len != GN_USB_IDENT_SIZE)
        return -1;
    memcpy(id->model, p, 16);
    id->model[16] = 0;
    memcpy(id->serial, p + 16, 16);
    id->serial[16] = 0;
    id->firmware = get32(p + 32);
    return 0;
}

size_t gn_usb_config_encode(uint8_t *p, const gn_usb_config *c)
{
    p[0] = (uint8_t)(int8_t)c->gain;
    p[1] = 0;
    put32(p + 2, c->integ_us);
    put32(p + 6, c->rate_mhz);
    return GN_USB_CONFIG_SIZE;
}

int gn_usb_config_decode(const uint8_t *p, size_t len, gn_usb_config *c)
{
    if (len != GN_USB_CONFIG_SIZE)
        return -1;
    c->gain = (int8_t)p[0];
    c->integ_us = get32(p + 2);
    c->rate_mhz = get32(p + 6);
    return 0;
}

size_t gn_usb_read_encode(uint8_t *p, const gn_usb_sample *s)
{
    putf64(p, s->value);
    p[8] = (uint8_t)s->gain;
    p[9] = (uint8_t)s->flags;
    return GN_USB_READ_SIZE;
}

int gn_usb_read_decode(const uint8_t *p, size_t len, gn_usb_sample *s)
{
    if (len != GN_USB_READ_SIZE)
        return -1;
    s->tick = 0;
    s->value = getf64(p);
    s->gain = p[8];
    s->flags = p[9];
    return 0;
}

size_t gn_usb_sreq_encode(uint8_t *p, unsigned max)
{
    put16(p, max);
    return 2;
}

int gn_usb_sreq_decode(const uint8_t *p, size_t len, unsigned *max)
{
    if (len != 2)
        return -1;
    *max = get16(p);
    return 0;
}

size_t gn_usb_stream_encode(uint8_t *p, const gn_usb_sample *s, size_t n)
{
    put16(p, (unsigned)n);
    for (size_t k = 0; k < n; k++) {
        uint8_t *q = p + 2 + k * GN_USB_SAMPLE_SIZE;
        put32(q, s[k].tick);
        putf64(q + 4, s[k].value);
        q[12] = (uint8_t)s[k].gain;
        q[13] = (uint8_t)s[k].flags;
    }
    return 2 + n * GN_USB_SAMPLE_SIZE;
}

int gn_usb_stream_decode(const uint8_t *p, size_t len, gn_usb_sample *s, size_t cap, size_t *n)
{
    *n = 0;
    if (len < 2)
        return -1;
    size_t c = get16(p);
    if (c > cap || c > GN_USB_STREAM_MAX || len != 2 + c * GN_USB_SAMPLE_SIZE)
        return -1;
    for (size_t k = 0; k < c; k++) {
        const uint8_t *q = p + 2 + k * GN_USB_SAMPLE_SIZE;
        s[k].tick = get32(q);
        s[k].value = getf64(q + 4);
        s[k].gain = q[12];
        s[k].flags = q[13];
    }
    *n = c;
    return 0;
}

size_t gn_usb_status_encode(uint8_t *p, unsigned err, int streaming)
{
    put16(p, err);
    p[2] = streaming ? 1 : 0;
    return GN_USB_STATUS_SIZE;
}

int gn_usb_status_decode(const uint8_t *p, size_t len, unsigned *err, int *streaming)
{
    if (len != GN_USB_STATUS_SIZE)
        return -1;
    *err = get16(p);
    *streaming = p[2] != 0;
    return 0;
}
