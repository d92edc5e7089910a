/* server.c — goniod's control server: the listeners, the client table and the poll()
 * iteration that goniod's main loop calls. Each iteration accepts new connections, reads
 * and answers requests (server_client.c, server_req.c), forwards the core's events to
 * the clients that asked with WATCH, and sends what the sockets take — never waiting on
 * any one client. Single-threaded: only the thread that calls gn_server_poll touches it. */
#define GN_LOG_PREFIX "server"
#include "server_int.h"

#include <errno.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#define FULL_MSG_MAX 256

int gn_server_open(gn_server **out, gn_core *core, const gn_server_cfg *cfg, gn_err *e)
{
    *out = NULL;
    int want_unix = cfg->socket_path && cfg->socket_path[0];
    if (!want_unix && cfg->tcp_port == 0)
        return gn_err_set(e, GN_EINVAL, "control server: no Unix socket and no TCP port");
    gn_server *s = calloc(1, sizeof *s);
    if (!s)
        return gn_err_set(e, GN_ENOMEM, "control server: out of memory");
    s->core = core;
    s->unix_fd = s->tcp_fd = -1;
    s->max_clients = cfg->max_clients ? cfg->max_clients : GN_SERVER_MAX_CLIENTS;
    s->queue_bytes = cfg->client_queue_bytes ? cfg->client_queue_bytes : GN_SERVER_QUEUE_BYTES;
    json_t *b = gn_proto_banner(cfg->release ? cfg->release : GN_SERVER_RELEASE);
    int rc = gn_proto_encode(b, &s->banner, &s->banner_len, e);
    json_decref(b);
    if (!rc && !(s->cl = calloc(s->max_clients, sizeof *s->cl)))
        rc = gn_err_set(e, GN_ENOMEM, "control server: out of memory");
    if (!rc && want_unix) {
        if (!(s->path = strdup(cfg->socket_path)))
            rc = gn_err_set(e, GN_ENOMEM, "control server: out of memory");
        else if ((rc = gn_srv_listen_unix(s->path, &s->sock_dev, &s->sock_ino, e)) >= 0) {
            s->unix_fd = rc;
            rc = 0;
        } else {
            free(s->path);
            s->path = NULL;
        }
    }
    if (!rc && cfg->tcp_port != 0) {
        if ((rc = gn_srv_listen_tcp(cfg->tcp_port, &s->tcp_port, e)) >= 0) {
            s->tcp_fd = rc;
            rc = 0;
        }
    }
    if (rc) {
        gn_server_close(s);
        return rc;
    }
    GN_LOG_INFO("listening on %s%s%s", s->path ? s->path : "",
                s->path && s->tcp_fd >= 0 ? " and " : "", s->tcp_fd >= 0 ? "127.0.0.1" : "");
    *out = s;
    return 0;
}

void gn_server_close(gn_server *s)
{
    if (!s)
        return;
    for (size_t k = 0; k < s->ncl; k++)
        gn_srv_client_free(s->cl[k]);
    if (s->unix_fd >= 0)
        close(s->unix_fd);
    if (s->tcp_fd >= 0)
        close(s->tcp_fd);
    struct stat st;
    if (s->path && lstat(s->path, &st) == 0 && st.st_dev == s->sock_dev &&
        st.st_ino == s->sock_ino)
        unlink(s->path);
    free(s->path);
    free(s->banner);
    free(s->cl);
    free(s->pfd);
    free(s);
}

int gn_server_tcp_port(const gn_server *s)
{
    return s->tcp_fd >= 0 ? s->tcp_port : 0;
}

size_t gn_server_clients(const gn_server *s)
{
    return s->ncl;
}

/* Turn away a connection beyond max_clients: one ERROR line, then close. */
static void refuse(gn_server *s, int fd)
{
    char buf[FULL_MSG_MAX];
    int n = snprintf(buf, sizeof buf,
                     "{\"class\":\"ERROR\",\"message\":\"too many clients (%zu connected); "
                     "try again later\"}\n",
                     s->ncl);
    if (n > 0 && (size_t)n < sizeof buf && send(fd, buf, (size_t)n, MSG_NOSIGNAL | MSG_DONTWAIT) < 0)
        GN_LOG_DEBUG("refused client: send: %s", strerror(errno));
    close(fd);
}

/* Accept what is waiting on listener lfd (a bounded batch). */
static void accept_from(gn_server *s, int lfd, int tcp)
{
    for (int k = 0; k < GN_SRV_ACCEPT_BATCH; k++) {
        struct sockaddr_storage sa;
        socklen_t len = sizeof sa;
        int fd = accept(lfd, (struct sockaddr *)&sa, &len);
        if (fd < 0) {
            if (errno == EINTR || errno == ECONNABORTED)
                continue;
            if (errno != EAGAIN && errno != EWOULDBLOCK)
                GN_LOG_WARN("accept: %s", strerror(errno)); /* EMFILE &c.: retried next time */
            return;
        }
        if (s->ncl >= s->max_clients) {
            GN_LOG_WARN("connection refused: already %zu clients", s->ncl);
            refuse(s, fd);
            continue;
        }
        char peer[48] = "unix";
        if (tcp && sa.ss_family == AF_INET) {
            const struct sockaddr_in *in = (const struct sockaddr_in *)&sa;
            char ip[INET_ADDRSTRLEN] = "?";
            inet_ntop(AF_INET, &in->sin_addr, ip, sizeof ip);
            snprintf(peer, sizeof peer, "%s:%u", ip, (unsigned)ntohs(in->sin_port));
        }
        gn_srv_client *c = gn_srv_client_new(s, fd, peer);
        if (!c)
            continue;
        s->cl[s->ncl++] = c;
        gn_srv_client_flush(c);
        GN_LOG_DEBUG("%s: connected", c->name);
    }
}

/* Forward the core's queued events (a batch bounded in count and bytes, so sockets are
 * flushed between bursts) to every watching client. */
static void drain_events(gn_server *s)
{
    s->events_pending = 0;
    size_t bytes = 0;
    for (int k = 0; k < GN_SRV_EVENT_BATCH && bytes < GN_SRV_EVENT_BYTES; k++) {
        json_t *ev = NULL;
        if (gn_core_next_event(s->core, &ev) != 1)
            return;
        int watchers = 0;
        for (size_t j = 0; j < s->ncl; j++)
            watchers += s->cl[j]->watch && !s->cl[j]->dead;
        if (watchers) {
            char *line = NULL;
            size_t len = 0;
            gn_err e = {0};
            if (gn_proto_encode(ev, &line, &len, &e) == 0) {
                for (size_t j = 0; j < s->ncl; j++)
                    if (s->cl[j]->watch)
                        gn_srv_client_queue(s, s->cl[j], line, len);
                free(line);
                bytes += len;
            } else {
                GN_LOG_ERR("core event not sent: %s", e.msg);
            }
        }
        json_decref(ev);
    }
    s->events_pending = 1;
}

/* Make room for n poll entries. 0, or GN_ENOMEM. */
static int pfd_reserve(gn_server *s, size_t n, gn_err *e)
{
    if (n <= s->pfd_cap)
        return 0;
    struct pollfd *p = realloc(s->pfd, n * sizeof *p);
    if (!p)
        return gn_err_set(e, GN_ENOMEM, "control server: out of memory");
    s->pfd = p;
    s->pfd_cap = n;
    return 0;
}

/* Close and forget the clients marked dead, keeping the others in order. */
static void reap(gn_server *s)
{
    size_t kept = 0;
    for (size_t k = 0; k < s->ncl; k++) {
        gn_srv_client *c = s->cl[k];
        if (c->dead) {
            GN_LOG_DEBUG("%s: disconnected", c->name);
            gn_srv_client_free(c);
        } else {
            s->cl[kept++] = c;
        }
    }
    s->ncl = kept;
}

int gn_server_poll(gn_server *s, int timeout_ms, gn_err *e)
{
    size_t ncl = s->ncl; /* clients polled this iteration: accepted ones come after them */
    int rc = pfd_reserve(s, ncl + 3, e);
    if (rc)
        return rc;
    struct pollfd *p = s->pfd;
    size_t n = 0;
    int efd = gn_core_event_fd(s->core);
    size_t at_unix = SIZE_MAX, at_tcp = SIZE_MAX;
    if (s->unix_fd >= 0) {
        at_unix = n;
        p[n++] = (struct pollfd){.fd = s->unix_fd, .events = POLLIN};
    }
    if (s->tcp_fd >= 0) {
        at_tcp = n;
        p[n++] = (struct pollfd){.fd = s->tcp_fd, .events = POLLIN};
    }
    if (efd >= 0) /* only wakes us: the core's queue is drained every iteration */
        p[n++] = (struct pollfd){.fd = efd, .events = POLLIN};
    size_t first_client = n;
    for (size_t k = 0; k < ncl; k++) {
        gn_srv_client *c = s->cl[k];
        short ev = (short)((c->closing ? 0 : POLLIN) | (c->out_pos < c->out_len ? POLLOUT : 0));
        p[n++] = (struct pollfd){.fd = c->fd, .events = ev};
    }
    if (s->events_pending || (efd < 0 && (timeout_ms < 0 || timeout_ms > 50)))
        timeout_ms = s->events_pending ? 0 : 50; /* no fd to wait on: look again soon */
    int r = poll(p, (nfds_t)n, timeout_ms);
    if (r < 0) {
        if (errno == EINTR)
            return 0;
        return gn_err_set(e, GN_EIO, "control server: poll: %s", strerror(errno));
    }
    for (size_t k = 0; k < ncl; k++) {
        gn_srv_client *c = s->cl[k];
        short re = p[first_client + k].revents;
        if (re & POLLNVAL)
            c->dead = 1;
        else if ((re & (POLLIN | POLLHUP | POLLERR)) && !c->closing)
            gn_srv_client_read(s, c);
        else if (re & (POLLHUP | POLLERR))
            c->dead = 1; /* closing and the peer is gone: nothing left to deliver */
    }
    drain_events(s);
    gn_srv_submit_done(s);
    if (at_unix != SIZE_MAX && (p[at_unix].revents & POLLIN))
        accept_from(s, s->unix_fd, 0);
    if (at_tcp != SIZE_MAX && (p[at_tcp].revents & POLLIN))
        accept_from(s, s->tcp_fd, 1);
    for (size_t k = 0; k < s->ncl; k++)
        if (s->cl[k]->out_pos < s->cl[k]->out_len || s->cl[k]->closing)
            gn_srv_client_flush(s->cl[k]);
    reap(s);
    return 0;
}
