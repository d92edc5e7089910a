/* wire_line.c — the line-protocol instrument server: one thread per instrument, a TCP
 * listener (one client at a time, back to accept after a disconnect) or the master side
 * of a pty pair whose slave is published as a symlink. It frames command lines (LF, CR
 * or CR LF; a reply ends with the terminator its request used), hands each to the
 * command handler (wire_line_cmd.c) and applies injected faults to the next replies. */
#define _GNU_SOURCE
#include "wire_line_int.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pthread.h>
#include <pty.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#define LINE_MAX_IN 4096

struct gn_wire_line {
    gn_wl_state st;
    int pty;           /* 1: pty pair, 0: TCP */
    int lfd, port;     /* TCP listener */
    int master, slave; /* pty (the slave kept open so the master never hangs up) */
    char path[256];    /* the published symlink */
    int wake[2];       /* stop → the thread's poll */
    pthread_t th;
    pthread_mutex_t mu; /* fault, count, requests, stop */
    int fault, fcount, stop;
    unsigned long requests;
    char reply[GN_WL_REPLY + 8];
};

static int stopping(gn_wire_line *s)
{
    pthread_mutex_lock(&s->mu);
    int v = s->stop;
    pthread_mutex_unlock(&s->mu);
    return v;
}

/* Write all bytes within 1 s; -1 when the peer is gone or stuck. */
static int write_all(int fd, const char *p, size_t n)
{
    while (n > 0) {
        ssize_t w = send(fd, p, n, MSG_NOSIGNAL);
        if (w < 0 && errno == ENOTSOCK)
            w = write(fd, p, n);
        if (w > 0) {
            p += w;
            n -= (size_t)w;
            continue;
        }
        if (w < 0 && errno != EAGAIN && errno != EINTR)
            return -1;
        struct pollfd q = {.fd = fd, .events = POLLOUT};
        if (poll(&q, 1, 1000) <= 0)
            return -1;
    }
    return 0;
}

/* Take the fault for the next reply, if one is armed. */
static int next_fault(gn_wire_line *s)
{
    pthread_mutex_lock(&s->mu);
    int f = 0;
    if (s->fcount > 0) {
        f = s->fault;
        s->fcount--;
    }
    pthread_mutex_unlock(&s->mu);
    return f;
}

/* One command line; -1 to drop the connection. */
static int one_line(gn_wire_line *s, int fd, const char *line, const char *eol)
{
    pthread_mutex_lock(&s->mu);
    s->requests++;
    pthread_mutex_unlock(&s->mu);
    int has = 0;
    gn_wl_handle(&s->st, line, s->reply, GN_WL_REPLY, &has);
    if (!has)
        return 0;
    size_t n = strlen(s->reply);
    switch (next_fault(s)) {
    case GN_WF_SILENCE: return 0;
    case GN_WF_DROP: return -1;
    case GN_WF_GARBAGE: {
        char junk[16] = "\x15\xfe\x80#\x07\xff\x01"; /* then the terminator, one write */
        size_t j = strlen(junk);
        memcpy(junk + j, eol, strlen(eol) + 1);
        return write_all(fd, junk, strlen(junk));
    }
    case GN_WF_PARTIAL: return write_all(fd, s->reply, n > 1 ? n / 2 : 1);
    default: break;
    }
    memcpy(s->reply + n, eol, strlen(eol) + 1);
    return write_all(fd, s->reply, n + strlen(eol));
}

/* Serve one connection (or the pty) until the peer goes (0) or stop (1). */
static int serve(gn_wire_line *s, int fd)
{
    char in[LINE_MAX_IN];
    size_t nin = 0;
    for (;;) {
        struct pollfd p[2] = {{.fd = fd, .events = POLLIN}, {.fd = s->wake[0], .events = POLLIN}};
        int n = poll(p, 2, 500);
        if (stopping(s))
            return 1;
        if (n <= 0)
            continue;
        if (!(p[0].revents & (POLLIN | POLLHUP | POLLERR)))
            continue;
        ssize_t r = read(fd, in + nin, sizeof in - nin);
        if (r == 0)
            return 0;
        if (r < 0) {
            if (errno == EAGAIN || errno == EINTR)
                continue;
            if (s->pty && errno == EIO) { /* no slave open (cannot happen: we hold one) */
                usleep(10000);
                continue;
            }
            return 0;
        }
        nin += (size_t)r;
        size_t start = 0;
        for (size_t k = 0; k < nin; k++) {
            if (in[k] != '\n' && in[k] != '\r')
                continue;
            const char *eol = "\n";
            size_t end = k;
            if (in[k] == '\r') {
                eol = "\r";
                if (k + 1 < nin && in[k + 1] == '\n') {
                    eol = "\r\n";
                    k++;
                }
            }
            in[end] = '\0';
            if (end > start && one_line(s, fd, in + start, eol) < 0)
                return 0;
            start = k + 1;
        }
        memmove(in, in + start, nin - start);
        nin -= start;
        if (nin == sizeof in) /* a line too long for any command: drop it */
            nin = 0;
    }
}

static void *run(void *arg)
{
    gn_wire_line *s = arg;
    while (!stopping(s)) {
        if (s->pty) {
            serve(s, s->master);
            continue;
        }
        struct pollfd p[2] = {{.fd = s->lfd, .events = POLLIN},
                              {.fd = s->wake[0], .events = POLLIN}};
        if (poll(p, 2, 500) <= 0 || !(p[0].revents & POLLIN))
            continue;
        int c = accept4(s->lfd, NULL, NULL, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (c < 0)
            continue;
        int one = 1; /* one reply, one segment: no Nagle delay between parts */
        setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        serve(s, c);
        close(c);
    }
    return NULL;
}

static int make(gn_wire_line **out, gn_wire *w, const char *device, const char *protocol, gn_err *e)
{
    *out = NULL;
    int p = gn_wl_proto(protocol);
    if (p < 0)
        return gn_err_set(e, GN_EINVAL,
                          "line simulator: unknown protocol '%s' (scpi-lamp, "
                          "shutter, sr830)",
                          protocol ? protocol : "(null)");
    gn_wire_line *s = calloc(1, sizeof *s);
    if (!s)
        return gn_err_set(e, GN_ENOMEM, "line simulator: out of memory");
    s->lfd = s->master = s->slave = s->wake[0] = s->wake[1] = -1;
    int rc = gn_wl_state_init(&s->st, w, device, p, e);
    if (rc || pipe2(s->wake, O_CLOEXEC | O_NONBLOCK) < 0) {
        if (!rc)
            rc = gn_err_set(e, GN_EIO, "line simulator: pipe: %s", strerror(errno));
        gn_wl_state_free(&s->st);
        free(s);
        return rc;
    }
    pthread_mutex_init(&s->mu, NULL);
    *out = s;
    return 0;
}

static void destroy(gn_wire_line *s)
{
    if (s->lfd >= 0)
        close(s->lfd);
    if (s->master >= 0)
        close(s->master);
    if (s->slave >= 0)
        close(s->slave);
    if (s->path[0])
        unlink(s->path);
    close(s->wake[0]);
    close(s->wake[1]);
    pthread_mutex_destroy(&s->mu);
    gn_wl_state_free(&s->st);
    free(s);
}

static int start(gn_wire_line *s, gn_err *e)
{
    int rc = pthread_create(&s->th, NULL, run, s);
    if (rc) {
        destroy(s);
        return gn_err_set(e, GN_EIO, "line simulator: thread: %s", strerror(rc));
    }
    return 0;
}

int gn_wire_line_tcp(gn_wire_line **out, gn_wire *w, const char *device, const char *protocol,
                     const char *host, int port, gn_err *e)
{
    gn_wire_line *s;
    int rc = make(&s, w, device, protocol, e);
    if (rc)
        return rc;
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    if (inet_pton(AF_INET, host ? host : "127.0.0.1", &a.sin_addr) != 1) {
        destroy(s);
        return gn_err_set(e, GN_EINVAL, "line simulator: host '%s': not an IPv4 address", host);
    }
    s->lfd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    int one = 1;
    socklen_t len = sizeof a;
    if (s->lfd < 0 || setsockopt(s->lfd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) < 0 ||
        bind(s->lfd, (struct sockaddr *)&a, sizeof a) < 0 || listen(s->lfd, 4) < 0 ||
        getsockname(s->lfd, (struct sockaddr *)&a, &len) < 0) {
        int err = errno;
        destroy(s);
        return gn_err_set(e, GN_EIO, "line simulator: listen on %s:%d: %s",
                          host ? host : "127.0.0.1", port, strerror(err));
    }
    s->port = ntohs(a.sin_port);
    if ((rc = start(s, e)))
        return rc;
    *out = s;
    return 0;
}

int gn_wire_line_pty(gn_wire_line **out, gn_wire *w, const char *device, const char *protocol,
                     const char *link, gn_err *e)
{
    gn_wire_line *s;
    int rc = make(&s, w, device, protocol, e);
    if (rc)
        return rc;
    s->pty = 1;
    struct termios tio;
    char name[128];
    if (openpty(&s->master, &s->slave, NULL, NULL, NULL) < 0 || tcgetattr(s->slave, &tio) < 0) {
        int err = errno;
        destroy(s);
        return gn_err_set(e, GN_EIO, "line simulator: openpty: %s", strerror(err));
    }
    cfmakeraw(&tio);
    tcsetattr(s->slave, TCSANOW, &tio);
    fcntl(s->master, F_SETFL, fcntl(s->master, F_GETFL) | O_NONBLOCK);
    if (ttyname_r(s->slave, name, sizeof name) != 0 || strlen(link) >= sizeof s->path) {
        destroy(s);
        return gn_err_set(e, GN_EIO, "line simulator: pty slave has no name");
    }
    unlink(link);
    if (symlink(name, link) < 0) {
        int err = errno;
        destroy(s);
        return gn_err_set(e, GN_EIO, "line simulator: symlink %s -> %s: %s", link, name,
                          strerror(err));
    }
    snprintf(s->path, sizeof s->path, "%s", link);
    if ((rc = start(s, e)))
        return rc;
    *out = s;
    return 0;
}

int gn_wire_line_port(const gn_wire_line *s)
{
    return s->port;
}

const char *gn_wire_line_path(const gn_wire_line *s)
{
    return s->path;
}

int gn_wire_line_inject(gn_wire_line *s, gn_wire_fault f, int count, gn_err *e)
{
    if (f != GN_WF_SILENCE && f != GN_WF_GARBAGE && f != GN_WF_PARTIAL && f != GN_WF_DROP)
        return gn_err_set(e, GN_EINVAL,
                          "line simulator: fault %d: only SILENCE, GARBAGE, "
                          "PARTIAL and DROP",
                          (int)f);
    if (f == GN_WF_DROP && s->pty)
        return gn_err_set(e, GN_EINVAL,
                          "line simulator: DROP needs TCP (a pty cannot hang "
                          "up on its client)");
    if (count < 0)
        return gn_err_set(e, GN_EINVAL, "line simulator: count %d < 0", count);
    pthread_mutex_lock(&s->mu);
    s->fault = (int)f;
    s->fcount = count;
    pthread_mutex_unlock(&s->mu);
    return 0;
}

unsigned long gn_wire_line_requests(const gn_wire_line *s)
{
    gn_wire_line *m = (gn_wire_line *)s; /* the lock is not part of the value */
    pthread_mutex_lock(&m->mu);
    unsigned long n = m->requests;
    pthread_mutex_unlock(&m->mu);
    return n;
}

void gn_wire_line_stop(gn_wire_line *s)
{
    if (!s)
        return;
    pthread_mutex_lock(&s->mu);
    s->stop = 1;
    pthread_mutex_unlock(&s->mu);
    (void)!write(s->wake[1], "x", 1);
    pthread_join(s->th, NULL);
    destroy(s);
}
