/* client_io.c — the client's socket I/O: poll()-based waits against a deadline on the
 * client's wall clock, sending a whole line while draining what the daemon sends, and
 * reading the next framed message. The socket is non-blocking throughout. */
#include "proto_int.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <poll.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

double gn_client_deadline(gn_client *c, double timeout_s)
{
    return timeout_s < 0 ? INFINITY : gn_clock_now(c->clock) + timeout_s;
}

/* poll() timeout in ms until deadline: -1 for never, 0 once it has passed. */
static int poll_ms(gn_client *c, double deadline)
{
    if (isinf(deadline))
        return -1;
    double ms = ceil((deadline - gn_clock_now(c->clock)) * 1e3);
    return ms <= 0 ? 0 : ms > INT_MAX ? INT_MAX : (int)ms;
}

static int closed_error(gn_client *c, gn_err *e)
{
    return gn_err_set(e, GN_EIO, "%s: the daemon closed the connection%s", c->name,
                      c->eof_partial ? " in the middle of a message" : "");
}

/* Read once from the socket into c->q: 1 bytes (or EOF) taken, 0 nothing there (EAGAIN). */
static int take(gn_client *c, gn_err *e)
{
    ssize_t n = recv(c->fd, c->rbuf, sizeof c->rbuf, 0);
    if (n > 0) {
        gn_err le = {0};
        if (gn_lineq_feed(&c->q, c->rbuf, (size_t)n, &le))
            return gn_err_set(e, le.code, "%s: %s", c->name, le.msg);
        return 1;
    }
    if (n == 0) {
        c->eof = 1;
        c->eof_partial = gn_lineq_pending(&c->q) > 0;
        return 1;
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
        return 0;
    if (errno == ECONNRESET) {
        c->eof = 1;
        c->eof_partial = gn_lineq_pending(&c->q) > 0;
        return 1;
    }
    return gn_err_set(e, GN_EIO, "%s: receive: %s", c->name, strerror(errno));
}

/* Wait for events on the socket before deadline: the revents, 0 on timeout, or GN_EIO. */
static int wait_fd(gn_client *c, short events, double deadline, gn_err *e)
{
    for (;;) {
        struct pollfd p = {.fd = c->fd, .events = events};
        int r = poll(&p, 1, poll_ms(c, deadline));
        if (r > 0)
            return p.revents ? p.revents : events;
        if (r == 0)
            return 0;
        if (errno != EINTR)
            return gn_err_set(e, GN_EIO, "%s: poll: %s", c->name, strerror(errno));
    }
}

int gn_client_send(gn_client *c, const char *buf, size_t n, double deadline, gn_err *e)
{
    size_t off = 0;
    while (off < n) {
        if (c->eof)
            return closed_error(c, e);
        ssize_t w = send(c->fd, buf + off, n - off, MSG_NOSIGNAL);
        if (w > 0) {
            off += (size_t)w;
            continue;
        }
        if (w < 0 && errno == EINTR)
            continue;
        if (w < 0 && (errno == EPIPE || errno == ECONNRESET)) {
            c->eof = 1;
            return closed_error(c, e);
        }
        if (w < 0 && errno != EAGAIN && errno != EWOULDBLOCK)
            return gn_err_set(e, GN_EIO, "%s: send: %s", c->name, strerror(errno));
        int ev = wait_fd(c, POLLIN | POLLOUT, deadline, e);
        if (ev < 0)
            return ev;
        if (ev == 0)
            return gn_err_set(e, GN_EIO, "%s: the daemon stopped reading (send timed out)",
                              c->name);
        if (ev & (POLLIN | POLLHUP | POLLERR)) {
            int rc = take(c, e);
            if (rc < 0)
                return rc;
        }
    }
    return 0;
}

int gn_client_read(gn_client *c, double deadline, json_t **msg, int *cls, long long *id, gn_err *e)
{
    *msg = NULL;
    for (;;) {
        const char *line;
        size_t len;
        gn_err le = {0};
        int rc = gn_lineq_pop(&c->q, &line, &len, &le);
        if (rc < 0)
            return gn_err_set(e, rc, "%s: the daemon sent a %s", c->name, le.msg);
        if (rc == 1) {
            if (gn_proto_parse_message(line, len, msg, cls, id, &le))
                return gn_err_set(e, le.code, "%s: the daemon sent a malformed message: %s",
                                  c->name, le.msg);
            return 1;
        }
        if (c->eof)
            return closed_error(c, e);
        int ev = wait_fd(c, POLLIN, deadline, e);
        if (ev <= 0)
            return ev;
        if ((rc = take(c, e)) < 0)
            return rc;
    }
}
