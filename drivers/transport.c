/* transport.c — gn_tr: the byte stream under the serial-style drivers. One non-blocking
 * descriptor per link (TCP socket, tty, libserialport handle, or a caller's fd), every
 * wait bounded by poll and the configured timeout, pacing between writes, line framing
 * with garbage and length checks, and the query exchange that flushes stale input and
 * reconnects a lost link. Opening each kind lives in transport_{tcp,tty,sp}.c. */
#include "transport_int.h"

#include <errno.h>
#include <fcntl.h>
#include <libserialport.h>
#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#define INBUF 16384 /* bytes received and not yet consumed */

struct gn_tr {
    gn_tr_cfg c;
    char who[96];
    int fd;             /* -1 while closed */
    struct sp_port *sp; /* GN_TR_SERIAL */
    int lost;           /* the link broke (EOF, reset): reconnect before the next query */
    double last_write;  /* CLOCK_MONOTONIC end of the last write, for pacing */
    char in[INBUF];
    size_t nin;
    unsigned long long nw, nr;
};

double gn_tri_mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void sleep_s(double dt)
{
    if (dt <= 0)
        return;
    struct timespec ts = {(time_t)dt, (long)((dt - floor(dt)) * 1e9)};
    while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
        ;
}

static int link_open(gn_tr *t, gn_err *e)
{
    t->lost = 0;
    t->nin = 0;
    switch (t->c.kind) {
    case GN_TR_TCP: return gn_tri_tcp_open(&t->c, &t->fd, e);
    case GN_TR_TTY: return gn_tri_tty_open(&t->c, &t->fd, e);
    case GN_TR_SERIAL: return gn_tri_sp_open(&t->c, &t->sp, &t->fd, e);
    case GN_TR_FD: {
        if (t->c.fd < 0)
            return gn_err_set(e, GN_EINVAL, "fd %d: not a descriptor", t->c.fd);
        int fl = fcntl(t->c.fd, F_GETFL);
        if (fl < 0 || fcntl(t->c.fd, F_SETFL, fl | O_NONBLOCK) < 0)
            return gn_err_set(e, GN_EIO, "fd %d: %s", t->c.fd, strerror(errno));
        t->fd = t->c.fd;
        return 0;
    }
    }
    return gn_err_set(e, GN_EINVAL, "unknown transport kind %d", (int)t->c.kind);
}

static void link_close(gn_tr *t)
{
    if (t->c.kind == GN_TR_SERIAL) {
        gn_tri_sp_close(t->sp);
        t->sp = NULL;
    } else if (t->fd >= 0 && (t->c.kind != GN_TR_FD || t->c.own_fd)) {
        close(t->fd);
    }
    t->fd = -1;
}

int gn_tr_open(gn_tr **out, const gn_tr_cfg *c, const char *who, gn_err *e)
{
    *out = NULL;
    gn_tr *t = calloc(1, sizeof *t);
    if (!t)
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", who);
    t->c = *c;
    if (!t->c.eol[0])
        snprintf(t->c.eol, sizeof t->c.eol, "\n");
    if (t->c.baud <= 0)
        t->c.baud = 9600;
    if (!(t->c.timeout > 0))
        t->c.timeout = 1.0;
    if (!(t->c.pace >= 0))
        t->c.pace = 0;
    if (t->c.retries < 0)
        t->c.retries = 0;
    snprintf(t->who, sizeof t->who, "%s", who ? who : "transport");
    t->fd = -1;
    gn_err in;
    gn_err_clear(&in);
    int rc = link_open(t, &in);
    if (rc) {
        gn_err_set(e, rc, "%s: %s", t->who, in.msg);
        free(t);
        return rc;
    }
    *out = t;
    return 0;
}

void gn_tr_close(gn_tr *t)
{
    if (!t)
        return;
    link_close(t);
    free(t);
}

int gn_tr_reconnect(gn_tr *t, gn_err *e)
{
    if (t->c.kind == GN_TR_FD)
        return gn_err_set(e, GN_ESTATE, "%s: a caller's fd cannot be reopened", t->who);
    link_close(t);
    gn_err in;
    gn_err_clear(&in);
    int rc = link_open(t, &in);
    if (rc) { /* a link that was there and is gone is an I/O failure, refused or not */
        t->lost = 1;
        return gn_err_set(e, rc == GN_ENOTFOUND ? GN_EIO : rc, "%s: reconnect: %s", t->who,
                          in.msg);
    }
    return 0;
}

/* One read(2) of what is there (0 bytes: EOF); -errno on failure. */
static ssize_t raw_read(gn_tr *t, void *buf, size_t cap)
{
    ssize_t n;
    if (t->c.kind == GN_TR_SERIAL) {
        enum sp_return r = sp_nonblocking_read(t->sp, buf, cap);
        if (r < 0)
            return -EIO;
        return r == 0 ? -EAGAIN : (ssize_t)r; /* libserialport reports no data as 0 */
    }
    n = read(t->fd, buf, cap);
    return n < 0 ? -errno : n;
}

static ssize_t raw_write(gn_tr *t, const void *buf, size_t n)
{
    if (t->c.kind == GN_TR_SERIAL) {
        enum sp_return r = sp_nonblocking_write(t->sp, buf, n);
        return r < 0 ? -EIO : (r == 0 ? -EAGAIN : (ssize_t)r);
    }
    ssize_t w = send(t->fd, buf, n, MSG_NOSIGNAL);
    if (w < 0 && errno == ENOTSOCK)
        w = write(t->fd, buf, n);
    return w < 0 ? -errno : w;
}

/* Wait until fd is ready for events, at most `left` s: 1 ready, 0 timeout, 2 hang-up. */
static int wait_fd(gn_tr *t, short events, double left)
{
    for (;;) {
        struct pollfd p = {.fd = t->fd, .events = events};
        int ms = left > 0 ? (int)ceil(left * 1000) : 0;
        int n = poll(&p, 1, ms);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return 0;
        if (p.revents & events)
            return 1;
        return 2; /* POLLHUP / POLLERR / POLLNVAL without data */
    }
}

static int lost(gn_tr *t, gn_err *e, const char *why)
{
    t->lost = 1;
    return gn_err_set(e, GN_EIO, "%s: connection lost (%s)", t->who, why);
}

/* Read what arrives within `left` s into buf (from the link, not the line buffer). */
static int fill(gn_tr *t, char *buf, size_t cap, size_t *got, double left, gn_err *e)
{
    *got = 0;
    if (t->fd < 0)
        return lost(t, e, "not connected");
    double deadline = gn_tri_mono() + left;
    for (;;) {
        double rem = deadline - gn_tri_mono();
        int w = wait_fd(t, POLLIN, rem);
        if (w == 0)
            return gn_err_set(e, GN_EIO, "%s: timeout", t->who);
        ssize_t n = raw_read(t, buf, cap);
        if (n > 0) {
            *got = (size_t)n;
            t->nr += (unsigned long long)n;
            return 0;
        }
        if (n == 0)
            return lost(t, e, "end of stream");
        if (n == -EAGAIN || n == -EINTR) {
            if (w == 2)
                return lost(t, e, "hang-up");
            if (deadline - gn_tri_mono() <= 0)
                return gn_err_set(e, GN_EIO, "%s: timeout", t->who);
            continue;
        }
        return lost(t, e, strerror((int)-n));
    }
}

int gn_tr_read(gn_tr *t, void *buf, size_t cap, size_t *got, double timeout, gn_err *e)
{
    *got = 0;
    if (cap == 0)
        return 0;
    if (t->nin) {
        size_t n = t->nin < cap ? t->nin : cap;
        memcpy(buf, t->in, n);
        memmove(t->in, t->in + n, t->nin - n);
        t->nin -= n;
        *got = n;
        return 0;
    }
    return fill(t, buf, cap, got, timeout < 0 ? t->c.timeout : timeout, e);
}

int gn_tr_lost(const gn_tr *t)
{
    return t->fd < 0 || t->lost;
}

void gn_tr_flush_input(gn_tr *t)
{
    t->nin = 0;
    if (t->fd < 0)
        return;
    char junk[4096];
    for (int k = 0; k < 64; k++) { /* at most 256 kB: a babbling device cannot hold us */
        if (wait_fd(t, POLLIN, 0) != 1)
            return;
        ssize_t n = raw_read(t, junk, sizeof junk);
        if (n <= 0)
            return;
        t->nr += (unsigned long long)n;
    }
}

int gn_tr_write(gn_tr *t, const void *buf, size_t n, gn_err *e)
{
    if (t->fd < 0)
        return lost(t, e, "not connected");
    if (t->c.pace > 0 && t->last_write > 0)
        sleep_s(t->last_write + t->c.pace - gn_tri_mono());
    const char *p = buf;
    double deadline = gn_tri_mono() + t->c.timeout;
    while (n > 0) {
        ssize_t w = raw_write(t, p, n);
        if (w > 0) {
            p += w;
            n -= (size_t)w;
            t->nw += (unsigned long long)w;
            continue;
        }
        if (w == -EAGAIN || w == -EINTR || w == 0) {
            double rem = deadline - gn_tri_mono();
            int r = rem > 0 ? wait_fd(t, POLLOUT, rem) : 0;
            if (r == 0)
                return gn_err_set(e, GN_EIO, "%s: write timeout (%zu bytes left)", t->who, n);
            if (r == 2)
                return lost(t, e, "hang-up");
            continue;
        }
        return lost(t, e, strerror((int)-w));
    }
    t->last_write = gn_tri_mono();
    return 0;
}

int gn_tr_send_line(gn_tr *t, const char *line, gn_err *e)
{
    char buf[1024];
    int n = snprintf(buf, sizeof buf, "%s%s", line, t->c.eol);
    if (n < 0 || (size_t)n >= sizeof buf)
        return gn_err_set(e, GN_EINVAL, "%s: command too long (%zu bytes)", t->who, strlen(line));
    return gn_tr_write(t, buf, (size_t)n, e);
}

/* Printable ASCII and tab: what a line-protocol reply may hold. */
static int text_byte(unsigned char c)
{
    return (c >= 0x20 && c < 0x7f) || c == '\t';
}

static int in_eol(const gn_tr *t, unsigned char c)
{
    return c && strchr(t->c.eol, c) != NULL;
}

/* The first n bytes of the line buffer as a quoted, bounded excerpt. */
static const char *excerpt(const gn_tr *t, size_t n, char *buf, size_t cap)
{
    size_t k = 0;
    for (size_t j = 0; j < n && k + 5 < cap; j++) {
        unsigned char c = (unsigned char)t->in[j];
        if (text_byte(c) && c != '\\')
            buf[k++] = (char)c;
        else
            k += (size_t)snprintf(buf + k, cap - k, "\\x%02x", c);
    }
    buf[k < cap ? k : cap - 1] = '\0';
    return buf;
}

/* After garbage: drop input through the end of the bad line (the next terminator),
 * waiting for it until the deadline, so its tail cannot pose as the next reply. */
static void skip_line(gn_tr *t, double deadline)
{
    size_t el = strlen(t->c.eol);
    for (;;) {
        for (size_t k = 0; k + el <= t->nin; k++)
            if (memcmp(t->in + k, t->c.eol, el) == 0) {
                memmove(t->in, t->in + k + el, t->nin - k - el);
                t->nin -= k + el; /* what follows is kept: the next line */
                return;
            }
        if (t->nin > el) { /* keep a possible partial terminator */
            memmove(t->in, t->in + t->nin - el, el);
            t->nin = el;
        }
        double left = deadline - gn_tri_mono();
        size_t got = 0;
        if (left <= 0 || fill(t, t->in + t->nin, sizeof t->in - t->nin, &got, left, NULL)) {
            t->nin = 0;
            return;
        }
        t->nin += got;
    }
}

int gn_tr_read_line(gn_tr *t, char *buf, size_t cap, gn_err *e)
{
    size_t el = strlen(t->c.eol), scanned = 0;
    double deadline = gn_tri_mono() + t->c.timeout;
    char ex[80];
    for (;;) {
        /* Look for the terminator and for garbage in what has come so far. */
        for (; scanned < t->nin; scanned++) {
            unsigned char c = (unsigned char)t->in[scanned];
            if (scanned + el <= t->nin && memcmp(t->in + scanned, t->c.eol, el) == 0) {
                if (scanned >= cap) {
                    gn_tr_flush_input(t);
                    return gn_err_set(e, GN_EFORMAT,
                                      "%s: reply line too long (%zu bytes, "
                                      "room for %zu)",
                                      t->who, scanned, cap - 1);
                }
                memcpy(buf, t->in, scanned);
                buf[scanned] = '\0';
                size_t used = scanned + el;
                memmove(t->in, t->in + used, t->nin - used);
                t->nin -= used;
                return 0;
            }
            if (!text_byte(c) && !in_eol(t, c)) {
                excerpt(t, scanned + 1 < 24 ? scanned + 1 : 24, ex, sizeof ex);
                skip_line(t, deadline);
                return gn_err_set(e, GN_EFORMAT, "%s: garbage (byte 0x%02x at %zu: '%s')", t->who,
                                  c, scanned, ex);
            }
            if (in_eol(t, c) && scanned + el > t->nin)
                break; /* maybe the start of a terminator still arriving */
        }
        if (t->nin >= cap + el || t->nin == sizeof t->in) {
            skip_line(t, deadline); /* its tail must not pose as the next reply */
            return gn_err_set(e, GN_EFORMAT, "%s: reply line too long (over %zu bytes)", t->who,
                              cap - 1);
        }
        double left = deadline - gn_tri_mono();
        size_t got = 0;
        gn_err in;
        gn_err_clear(&in);
        int rc =
            left > 0 ? fill(t, t->in + t->nin, sizeof t->in - t->nin, &got, left, &in) : GN_EIO;
        if (rc == 0) {
            t->nin += got;
            continue;
        }
        if (t->lost)
            return gn_err_set(e, rc, "%s", in.msg);
        if (t->nin) {
            excerpt(t, t->nin < 40 ? t->nin : 40, ex, sizeof ex);
            t->nin = 0;
            return gn_err_set(e, GN_EIO, "%s: timeout after %g s (partial line '%s')", t->who,
                              t->c.timeout, ex);
        }
        return gn_err_set(e, GN_EIO, "%s: timeout after %g s (no reply)", t->who, t->c.timeout);
    }
}

int gn_tr_query(gn_tr *t, const char *cmd, char *reply, size_t cap, gn_err *e)
{
    gn_err in;
    int rc = 0;
    for (int attempt = 0; attempt <= t->c.retries; attempt++) {
        gn_err_clear(&in);
        if (t->lost && t->c.kind != GN_TR_FD && (rc = gn_tr_reconnect(t, &in)))
            continue;
        gn_tr_flush_input(t);
        rc = gn_tr_send_line(t, cmd, &in);
        if (!rc)
            rc = gn_tr_read_line(t, reply, cap, &in);
        if (!rc)
            return 0;
        if (!t->lost || t->c.kind == GN_TR_FD)
            break; /* a timeout or garbage: the caller decides */
    }
    return gn_err_set(e, rc, "'%s': %s", cmd, in.msg);
}

void gn_tr_counts(const gn_tr *t, unsigned long long *written, unsigned long long *read)
{
    if (written)
        *written = t->nw;
    if (read)
        *read = t->nr;
}
