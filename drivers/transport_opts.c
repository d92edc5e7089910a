/* transport_opts.c — gn_tr_cfg from a device section: the "port" address (tcp:HOST:PORT,
 * serial:/dev/ttyUSB0, serial:usb:VID:PID[:SERIAL], tty:/path, fd:N) and the link
 * options baud, timeout, eol, pace, retries. Every error names the section and key. */
#include "drivers.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *where_of(const gn_dev_config *cfg)
{
    return cfg->where ? cfg->where : cfg->name;
}

/* Whole-string integer in base, within [lo, hi]. */
static int parse_long(const char *s, int base, long lo, long hi, long *out)
{
    if (!s || !*s)
        return -1;
    char *end;
    errno = 0;
    long v = strtol(s, &end, base);
    if (errno || *end || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

static int bad_port(const gn_dev_config *cfg, const char *v, const char *need, gn_err *e)
{
    return gn_err_set(e, GN_EINVAL, "%s: port = '%s': %s", where_of(cfg), v, need);
}

/* serial:usb:VID:PID[:SERIAL] with hex ids. */
static int parse_usb(gn_tr_cfg *t, const gn_dev_config *cfg, const char *v, const char *rest,
                     gn_err *e)
{
    char buf[160];
    snprintf(buf, sizeof buf, "%s", rest);
    char *pid = strchr(buf, ':');
    if (!pid)
        return bad_port(cfg, v, "expected serial:usb:VID:PID[:SERIAL] (hex ids)", e);
    *pid++ = '\0';
    char *ser = strchr(pid, ':');
    if (ser)
        *ser++ = '\0';
    long vid, p;
    if (parse_long(buf, 16, 0, 0xffff, &vid) || parse_long(pid, 16, 0, 0xffff, &p))
        return bad_port(cfg, v, "USB VID and PID are 1-4 hex digits", e);
    if (ser && (!*ser || strlen(ser) >= sizeof t->usb_serial))
        return bad_port(cfg, v, "empty or too long USB serial number", e);
    t->usb_vid = (int)vid;
    t->usb_pid = (int)p;
    if (ser)
        snprintf(t->usb_serial, sizeof t->usb_serial, "%s", ser);
    return 0;
}

static int parse_port(gn_tr_cfg *t, const gn_dev_config *cfg, const char *v, gn_err *e)
{
    if (strncmp(v, "tcp:", 4) == 0) {
        const char *hp = v + 4, *colon = strrchr(hp, ':');
        long port;
        if (!colon || colon == hp || (size_t)(colon - hp) >= sizeof t->host ||
            parse_long(colon + 1, 10, 1, 65535, &port))
            return bad_port(cfg, v, "expected tcp:HOST:PORT (port 1-65535)", e);
        t->kind = GN_TR_TCP;
        snprintf(t->host, sizeof t->host, "%.*s", (int)(colon - hp), hp);
        t->port = (int)port;
        return 0;
    }
    if (strncmp(v, "serial:usb:", 11) == 0) {
        t->kind = GN_TR_SERIAL;
        return parse_usb(t, cfg, v, v + 11, e);
    }
    if (strncmp(v, "serial:", 7) == 0 || strncmp(v, "tty:", 4) == 0) {
        int serial = v[0] == 's';
        const char *p = v + (serial ? 7 : 4);
        if (p[0] != '/' || strlen(p) >= sizeof t->path)
            return bad_port(cfg, v, "expected an absolute device path", e);
        t->kind = serial ? GN_TR_SERIAL : GN_TR_TTY;
        snprintf(t->path, sizeof t->path, "%s", p);
        return 0;
    }
    if (strncmp(v, "fd:", 3) == 0) {
        long fd;
        if (parse_long(v + 3, 10, 0, 1 << 20, &fd))
            return bad_port(cfg, v, "expected fd:N", e);
        t->kind = GN_TR_FD;
        t->fd = (int)fd;
        t->own_fd = 0;
        return 0;
    }
    return bad_port(cfg, v,
                    "expected tcp:HOST:PORT, serial:/dev/..., serial:usb:VID:PID"
                    "[:SERIAL], tty:/path or fd:N",
                    e);
}

static int set_eol(char eol[4], const char *v)
{
    if (strcmp(v, "lf") == 0)
        snprintf(eol, 4, "\n");
    else if (strcmp(v, "crlf") == 0)
        snprintf(eol, 4, "\r\n");
    else if (strcmp(v, "cr") == 0)
        snprintf(eol, 4, "\r");
    else
        return -1;
    return 0;
}

int gn_tr_cfg_from_dev(gn_tr_cfg *t, const gn_dev_config *cfg, const char *eol_default, gn_err *e)
{
    memset(t, 0, sizeof *t);
    t->fd = -1;
    t->baud = 9600;
    t->timeout = 1.0;
    t->retries = 2;
    const char *w = where_of(cfg);
    const char *port = gn_dev_opt_get(cfg, "port");
    if (!port)
        return gn_err_set(e, GN_EINVAL,
                          "%s: port: missing (tcp:HOST:PORT, serial:..., "
                          "tty:/path or fd:N)",
                          w);
    int rc = parse_port(t, cfg, port, e);
    if (rc)
        return rc;
    const char *v;
    long n;
    if ((v = gn_dev_opt_get(cfg, "baud")) && parse_long(v, 10, 50, 4000000, &n))
        return gn_err_set(e, GN_EINVAL, "%s: baud = '%s': expected 50..4000000", w, v);
    if (v)
        t->baud = (int)n;
    if ((rc = gn_dev_opt_double(cfg, "timeout", 1.0, &t->timeout, e)))
        return rc;
    if (!(t->timeout > 0 && t->timeout <= 3600))
        return gn_err_set(e, GN_ERANGE, "%s: timeout = %g: expected (0, 3600] s", w, t->timeout);
    if ((rc = gn_dev_opt_double(cfg, "pace", 0.0, &t->pace, e)))
        return rc;
    if (!(t->pace >= 0 && t->pace <= 10))
        return gn_err_set(e, GN_ERANGE, "%s: pace = %g: expected [0, 10] s", w, t->pace);
    if ((v = gn_dev_opt_get(cfg, "retries")) && parse_long(v, 10, 0, 100, &n))
        return gn_err_set(e, GN_EINVAL, "%s: retries = '%s': expected 0..100", w, v);
    if (v)
        t->retries = (int)n;
    v = gn_dev_opt_get(cfg, "eol");
    if (!v)
        v = eol_default ? eol_default : "lf";
    if (set_eol(t->eol, v))
        return gn_err_set(e, GN_EINVAL, "%s: eol = '%s': expected lf, crlf or cr", w, v);
    return 0;
}
