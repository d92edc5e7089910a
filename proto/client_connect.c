/* client_connect.c — opening the client's socket: the daemon's Unix socket or its
 * optional TCP listener, connected without blocking past the caller's timeout, with
 * errors that say what to check ("no such socket — is goniod running?"). */
#include "proto_int.h"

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
#include <sys/un.h>
#include <unistd.h>

#define RETRY_MS 10 /* pause before retrying a Unix socket whose backlog is full */

static double deadline_of(gn_clock *clk, double timeout_s)
{
    return timeout_s < 0 ? INFINITY : gn_clock_now(clk) + timeout_s;
}

static int ms_left(gn_clock *clk, double deadline)
{
    if (isinf(deadline))
        return -1;
    double ms = ceil((deadline - gn_clock_now(clk)) * 1e3);
    return ms <= 0 ? 0 : ms > 1e9 ? 1000000000 : (int)ms;
}

/* A non-blocking, close-on-exec stream socket of family af, or -1 with errno. */
static int new_socket(int af)
{
    int fd = socket(af, SOCK_STREAM, 0);
    if (fd < 0)
        return -1;
    int fl = fcntl(fd, F_GETFL);
    if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0 || fcntl(fd, F_SETFD, FD_CLOEXEC) < 0) {
        int err = errno;
        close(fd);
        errno = err;
        return -1;
    }
    return fd;
}

/* Connect fd to sa before deadline: 0, or -1 with errno (ETIMEDOUT on timeout). */
static int connect_by(int fd, const struct sockaddr *sa, socklen_t len, gn_clock *clk,
                      double deadline)
{
    for (;;) {
        if (connect(fd, sa, len) == 0)
            return 0;
        if (errno == EINTR)
            continue;
        if (errno == EAGAIN) { /* Unix socket, listen backlog full: try again shortly */
            int ms = ms_left(clk, deadline);
            if (ms == 0) {
                errno = ETIMEDOUT;
                return -1;
            }
            poll(NULL, 0, ms < 0 || ms > RETRY_MS ? RETRY_MS : ms);
            continue;
        }
        if (errno != EINPROGRESS)
            return -1;
        break;
    }
    for (;;) {
        struct pollfd p = {.fd = fd, .events = POLLOUT};
        int r = poll(&p, 1, ms_left(clk, deadline));
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0)
            return -1;
        if (r == 0) {
            errno = ETIMEDOUT;
            return -1;
        }
        int err = 0;
        socklen_t el = sizeof err;
        if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &el) < 0)
            return -1;
        if (err) {
            errno = err;
            return -1;
        }
        return 0;
    }
}

/* What to check when connecting failed with errno err. */
static const char *hint(int err)
{
    switch (err) {
    case ENOENT: return " (no such socket: is goniod running?)";
    case ECONNREFUSED: return " (is goniod running?)";
    case EACCES: return " (is this user in the socket's group?)";
    case ETIMEDOUT: return " (timed out)";
    default: return "";
    }
}

int gn_client_connect(gn_client **c, const char *socket_path, double timeout_s, gn_err *e)
{
    *c = NULL;
    struct sockaddr_un sa;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    if (!socket_path || !*socket_path)
        return gn_err_set(e, GN_EINVAL, "socket path: empty");
    if (strlen(socket_path) >= sizeof sa.sun_path)
        return gn_err_set(e, GN_EINVAL, "%s: socket path longer than %zu bytes", socket_path,
                          sizeof sa.sun_path - 1);
    memcpy(sa.sun_path, socket_path, strlen(socket_path) + 1);
    gn_clock *clk = gn_clock_wall_new();
    if (!clk)
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", socket_path);
    double deadline = deadline_of(clk, timeout_s);
    int fd = new_socket(AF_UNIX);
    if (fd < 0 || connect_by(fd, (struct sockaddr *)&sa, sizeof sa, clk, deadline) < 0) {
        int err = errno;
        if (fd >= 0)
            close(fd);
        gn_clock_free(clk);
        return gn_err_set(e, GN_EIO, "%s: connect: %s%s", socket_path, strerror(err), hint(err));
    }
    return gn_client_start(c, fd, socket_path, clk, deadline, e);
}

int gn_client_connect_tcp(gn_client **c, const char *host, int port, double timeout_s, gn_err *e)
{
    *c = NULL;
    char name[300], service[16];
    if (!host || !*host)
        host = "127.0.0.1";
    snprintf(name, sizeof name, strchr(host, ':') ? "[%.256s]:%d" : "%.256s:%d", host, port);
    if (port <= 0 || port > 65535)
        return gn_err_set(e, GN_EINVAL, "%s: port must be 1-65535", name);
    snprintf(service, sizeof service, "%d", port);
    struct addrinfo hints, *ai = NULL;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_NUMERICSERV;
    int g = getaddrinfo(host, service, &hints, &ai);
    if (g)
        return gn_err_set(e, GN_EIO, "%s: %s", name, gai_strerror(g));
    gn_clock *clk = gn_clock_wall_new();
    if (!clk) {
        freeaddrinfo(ai);
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", name);
    }
    double deadline = deadline_of(clk, timeout_s);
    int fd = -1, err = ECONNREFUSED;
    for (struct addrinfo *a = ai; a && fd < 0; a = a->ai_next) {
        fd = new_socket(a->ai_family);
        if (fd >= 0 && connect_by(fd, a->ai_addr, a->ai_addrlen, clk, deadline) < 0) {
            err = errno;
            close(fd);
            fd = -1;
        } else if (fd < 0) {
            err = errno;
        }
    }
    freeaddrinfo(ai);
    if (fd < 0) {
        gn_clock_free(clk);
        return gn_err_set(e, GN_EIO, "%s: connect: %s%s", name, strerror(err), hint(err));
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one); /* requests are small */
    return gn_client_start(c, fd, name, clk, deadline, e);
}
