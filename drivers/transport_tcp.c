/* transport_tcp.c — the TCP link of gn_tr: resolve, connect with a poll-bounded timeout,
 * and hand back a non-blocking socket with Nagle off (one command line = one segment). */
#include "transport_int.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

/* Connect one resolved address before the deadline; 0 with *fd, or -errno. */
static int try_addr(const struct addrinfo *ai, double deadline, int *fd)
{
    int s = socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, ai->ai_protocol);
    if (s < 0)
        return -errno;
    if (connect(s, ai->ai_addr, ai->ai_addrlen) < 0) {
        if (errno != EINPROGRESS) {
            int err = errno;
            close(s);
            return -err;
        }
        for (;;) {
            double left = deadline - gn_tri_mono();
            struct pollfd p = {.fd = s, .events = POLLOUT};
            int n = left > 0 ? poll(&p, 1, (int)ceil(left * 1000)) : 0;
            if (n < 0 && errno == EINTR)
                continue;
            if (n <= 0) {
                close(s);
                return -ETIMEDOUT;
            }
            break;
        }
        int err = 0;
        socklen_t len = sizeof err;
        getsockopt(s, SOL_SOCKET, SO_ERROR, &err, &len);
        if (err) {
            close(s);
            return -err;
        }
    }
    int one = 1;
    setsockopt(s, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    *fd = s;
    return 0;
}

int gn_tri_tcp_open(const gn_tr_cfg *c, int *fd, gn_err *e)
{
    char port[16];
    snprintf(port, sizeof port, "%d", c->port);
    struct addrinfo hints = {.ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM};
    struct addrinfo *res = NULL;
    int g = getaddrinfo(c->host, port, &hints, &res);
    if (g)
        return gn_err_set(e, GN_EIO, "tcp %s:%d: cannot resolve: %s", c->host, c->port,
                          gai_strerror(g));
    double deadline = gn_tri_mono() + (c->timeout > 0 ? c->timeout : 1.0);
    int rc = -ECONNREFUSED;
    for (struct addrinfo *ai = res; ai; ai = ai->ai_next)
        if ((rc = try_addr(ai, deadline, fd)) == 0)
            break;
    freeaddrinfo(res);
    if (rc) /* nobody listening is GN_ENOTFOUND (an unplugged device), the rest GN_EIO */
        return gn_err_set(e, rc == -ECONNREFUSED ? GN_ENOTFOUND : GN_EIO, "tcp %s:%d: connect: %s",
                          c->host, c->port, strerror(-rc));
    return 0;
}
