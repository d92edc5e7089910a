/* seam_tunnel.c — the USB seam over TCP to the tunnel simulator (sim/wire_usb.c), a
 * test/simulation transport in the spirit of usbip, much reduced: each bulk OUT is sent
 * as [u8 'O'][u8 ep][u16 len LE][data]; each bulk IN transfer is the next message
 * [u8 'I'][u8 ep][u16 len LE][data] the simulator sends. The connection closing means
 * unplugged. Timeouts are real seconds (poll). */
#include "usb_seam.h"

#include <errno.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

typedef struct tn_seam {
    gn_usb_seam base;
    int fd; /* -1 after a desynchronising timeout: the link counts as gone */
} tn_seam;

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Wait until fd is ready for ev or the deadline passes: 1 ready, 0 timeout, -1 error. */
static int wait_fd(int fd, short ev, double deadline)
{
    for (;;) {
        double left = deadline - mono();
        if (left <= 0)
            left = 0;
        struct pollfd p = {fd, ev, 0};
        int r = poll(&p, 1, (int)(left * 1000 + 0.999));
        if (r > 0)
            return 1;
        if (r == 0)
            return left <= 0 ? 0 : (mono() >= deadline ? 0 : 2);
        if (errno != EINTR)
            return -1;
    }
}

/* Read exactly n bytes before deadline. GN_USBS_OK, _TIMEOUT (with *part bytes read), or
 * _GONE on EOF/reset. */
static int read_all(int fd, uint8_t *buf, size_t n, double deadline, size_t *part)
{
    size_t got = 0;
    while (got < n) {
        int w = wait_fd(fd, POLLIN, deadline);
        if (w == 2)
            continue;
        if (w == 0) {
            *part = got;
            return GN_USBS_TIMEOUT;
        }
        if (w < 0)
            return GN_USBS_GONE;
        ssize_t r = recv(fd, buf + got, n - got, 0);
        if (r == 0 || (r < 0 && errno != EINTR && errno != EAGAIN))
            return GN_USBS_GONE;
        if (r > 0)
            got += (size_t)r;
    }
    *part = got;
    return GN_USBS_OK;
}

static int tn_out(gn_usb_seam *s, unsigned ep, const uint8_t *buf, size_t n, double timeout,
                  char *why, size_t wn)
{
    tn_seam *t = (tn_seam *)s;
    if (t->fd < 0) {
        snprintf(why, wn, "tunnel: link lost after a broken transfer");
        return GN_USBS_GONE;
    }
    if (n > 4096) {
        snprintf(why, wn, "tunnel: bulk OUT of %zu bytes too long", n);
        return GN_USBS_FAIL;
    }
    /* Late messages from an earlier timed-out exchange would desynchronise: drop them. */
    uint8_t junk[512];
    while (recv(t->fd, junk, sizeof junk, MSG_DONTWAIT) > 0)
        ;
    uint8_t msg[4 + 4096];
    msg[0] = 'O';
    msg[1] = (uint8_t)ep;
    msg[2] = (uint8_t)(n & 0xff);
    msg[3] = (uint8_t)(n >> 8);
    memcpy(msg + 4, buf, n);
    size_t sent = 0, total = n + 4;
    double deadline = mono() + timeout;
    while (sent < total) {
        int w = wait_fd(t->fd, POLLOUT, deadline);
        if (w == 2)
            continue;
        if (w == 0) {
            snprintf(why, wn, "tunnel: bulk OUT 0x%02x: timeout after %g s", ep, timeout);
            return GN_USBS_TIMEOUT;
        }
        ssize_t r = w < 0 ? -1 : send(t->fd, msg + sent, total - sent, MSG_NOSIGNAL);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0) {
            snprintf(why, wn, "tunnel: bulk OUT 0x%02x: connection lost (%s)", ep, strerror(errno));
            return GN_USBS_GONE;
        }
        sent += (size_t)r;
    }
    return GN_USBS_OK;
}

static int tn_in(gn_usb_seam *s, unsigned ep, uint8_t *buf, size_t cap, size_t *got, double timeout,
                 char *why, size_t wn)
{
    tn_seam *t = (tn_seam *)s;
    *got = 0;
    if (t->fd < 0) {
        snprintf(why, wn, "tunnel: link lost after a broken transfer");
        return GN_USBS_GONE;
    }
    double deadline = mono() + timeout;
    uint8_t h[4];
    size_t part = 0;
    int rc = read_all(t->fd, h, 4, deadline, &part);
    if (rc == GN_USBS_OK) {
        size_t len = (size_t)h[2] | (size_t)h[3] << 8;
        if (h[0] != 'I' || h[1] != (uint8_t)ep || len > cap) {
            snprintf(why, wn, "tunnel: bad message header %02x %02x len %zu", h[0], h[1], len);
            close(t->fd);
            t->fd = -1;
            return GN_USBS_FAIL;
        }
        rc = read_all(t->fd, buf, len, deadline, &part);
        if (rc == GN_USBS_OK) {
            *got = len;
            return GN_USBS_OK;
        }
        part += 4;
    }
    if (rc == GN_USBS_TIMEOUT) {
        snprintf(why, wn, "bulk IN 0x%02x: no reply within %g s", ep, timeout);
        if (part) { /* half a tunnel message: the stream is out of step */
            close(t->fd);
            t->fd = -1;
        }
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
    if (t->fd >= 0)
        close(t->fd);
    free(t);
}

static const gn_usb_seam_ops tn_ops = {tn_out, tn_in, tn_close};

int gn_usb_seam_tunnel_open(gn_usb_seam **out, const gn_usb_target *t, double timeout, char *why,
                            size_t wn)
{
    *out = NULL;
    char port[16];
    snprintf(port, sizeof port, "%d", t->port);
    struct addrinfo hints = {0}, *ai = NULL;
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    int g = getaddrinfo(t->host, port, &hints, &ai);
    if (g) {
        snprintf(why, wn, "tunnel %s:%d: %s", t->host, t->port, gai_strerror(g));
        return GN_USBS_FAIL;
    }
    int fd = -1, err = 0;
    for (struct addrinfo *a = ai; a && fd < 0; a = a->ai_next) {
        fd = socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK, a->ai_protocol);
        if (fd < 0) {
            err = errno;
            continue;
        }
        int r = connect(fd, a->ai_addr, a->ai_addrlen);
        if (r < 0 && errno == EINPROGRESS) {
            r = -1;
            errno = ETIMEDOUT;
            if (wait_fd(fd, POLLOUT, mono() + timeout) > 0) {
                socklen_t sl = sizeof err;
                err = 0;
                getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &sl);
                errno = err;
                r = err ? -1 : 0;
            }
        }
        if (r < 0) {
            err = errno;
            close(fd);
            fd = -1;
        }
    }
    freeaddrinfo(ai);
    if (fd < 0) {
        snprintf(why, wn, "tunnel %s:%d: %s", t->host, t->port, strerror(err));
        return err == ECONNREFUSED ? GN_USBS_GONE : GN_USBS_FAIL;
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    tn_seam *s = calloc(1, sizeof *s);
    if (!s) {
        close(fd);
        snprintf(why, wn, "out of memory");
        return GN_USBS_FAIL;
    }
    s->base.ops = &tn_ops;
    s->fd = fd;
    *out = &s->base;
    return GN_USBS_OK;
}
