/* server_client.c — one control connection's I/O: non-blocking reads framed into lines
 * (gn_lineq, 1 MiB per line) and handed to the request handler, and a bounded output
 * queue flushed as far as the socket takes it. A client that lets its queue overflow is
 * dropped rather than allowed to hold the server (or, through it, the sequencer). */
#define GN_LOG_PREFIX "server"
#include "server_int.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

gn_srv_client *gn_srv_client_new(gn_server *s, int fd, const char *peer)
{
    int fl = fcntl(fd, F_GETFL);
    if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0 || fcntl(fd, F_SETFD, FD_CLOEXEC) < 0) {
        GN_LOG_WARN("%s: fcntl: %s", peer, strerror(errno));
        close(fd);
        return NULL;
    }
    gn_srv_client *c = calloc(1, sizeof *c);
    if (!c) {
        GN_LOG_ERR("%s: out of memory for a new client", peer);
        close(fd);
        return NULL;
    }
    c->fd = fd;
    c->serial = ++s->next_serial;
    snprintf(c->name, sizeof c->name, "%s#%d", peer, fd);
    gn_lineq_init(&c->in, GN_PROTO_MAX_LINE);
    gn_srv_client_queue(s, c, s->banner, s->banner_len);
    return c;
}

void gn_srv_client_free(gn_srv_client *c)
{
    if (!c)
        return;
    if (c->fd >= 0)
        close(c->fd);
    gn_lineq_free(&c->in);
    free(c->out);
    free(c);
}

/* Make room for n more bytes in c's buffer: compact first, then grow. 0 or -1 (ENOMEM). */
static int reserve(gn_srv_client *c, size_t n)
{
    if (c->out_pos && c->out_len + n > c->out_cap) {
        memmove(c->out, c->out + c->out_pos, c->out_len - c->out_pos);
        c->out_len -= c->out_pos;
        c->out_pos = 0;
    }
    if (c->out_len + n <= c->out_cap)
        return 0;
    size_t cap = c->out_cap ? c->out_cap : 4096;
    while (cap < c->out_len + n)
        cap *= 2;
    char *p = realloc(c->out, cap);
    if (!p)
        return -1;
    c->out = p;
    c->out_cap = cap;
    return 0;
}

int gn_srv_client_queue(gn_server *s, gn_srv_client *c, const char *buf, size_t n)
{
    if (c->dead)
        return -1;
    size_t queued = c->out_len - c->out_pos;
    if (queued && queued + n > s->queue_bytes) {
        GN_LOG_WARN("%s: dropped: %zu bytes of output queued and it is not reading", c->name,
                    queued);
        c->dead = 1;
        return -1;
    }
    if (!queued)
        c->out_pos = c->out_len = 0;
    if (reserve(c, n) < 0) {
        GN_LOG_ERR("%s: dropped: out of memory for its output", c->name);
        c->dead = 1;
        return -1;
    }
    memcpy(c->out + c->out_len, buf, n);
    c->out_len += n;
    return 0;
}

int gn_srv_client_send(gn_server *s, gn_srv_client *c, json_t *msg, long long id)
{
    char *line = NULL;
    size_t len = 0;
    gn_err e = {0};
    int rc = gn_proto_encode(msg, &line, &len, &e);
    if (rc) {
        char cls[32];
        snprintf(cls, sizeof cls, "%s", gn_proto_class_of(msg) ? gn_proto_class_of(msg) : "a");
        GN_LOG_ERR("%s: cannot send %s message: %s", c->name, cls, e.msg);
        json_decref(msg);
        if (id < 0) /* an ERROR without id would answer whatever the client waits for */
            return c->dead ? -1 : 0;
        json_t *err = gn_proto_error(id, "%s reply not sent: %s", cls, e.msg);
        if (err && gn_proto_encode(err, &line, &len, &e) != 0)
            line = NULL;
        json_decref(err);
    } else {
        json_decref(msg);
    }
    if (!line) /* out of memory even for the ERROR */
        return c->dead ? -1 : 0;
    rc = gn_srv_client_queue(s, c, line, len);
    free(line);
    return rc;
}

/* Hand every complete line queued in c's framer to the request handler. */
static void handle_lines(gn_server *s, gn_srv_client *c)
{
    while (!c->dead && !c->closing) {
        const char *line;
        size_t len;
        gn_err e = {0};
        int rc = gn_lineq_pop(&c->in, &line, &len, &e);
        if (rc == 0)
            return;
        if (rc == 1)
            gn_srv_handle_line(s, c, line, len);
        else
            gn_srv_handle_overlong(s, c);
    }
}

void gn_srv_client_read(gn_server *s, gn_srv_client *c)
{
    for (int round = 0; round < GN_SRV_RECV_ROUNDS && !c->dead && !c->closing; round++) {
        ssize_t n = recv(c->fd, s->rbuf, sizeof s->rbuf, 0);
        if (n > 0) {
            gn_err e = {0};
            if (gn_lineq_feed(&c->in, s->rbuf, (size_t)n, &e) != 0) {
                GN_LOG_ERR("%s: dropped: %s", c->name, e.msg);
                c->dead = 1;
                return;
            }
            handle_lines(s, c);
            if ((size_t)n < sizeof s->rbuf)
                return; /* drained for now */
            continue;
        }
        if (n == 0) { /* the peer finished sending: answer what it sent, then close */
            handle_lines(s, c);
            c->closing = 1;
            return;
        }
        if (errno == EINTR)
            continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK)
            return;
        if (errno != ECONNRESET)
            GN_LOG_WARN("%s: receive: %s", c->name, strerror(errno));
        c->dead = 1;
        return;
    }
}

void gn_srv_client_flush(gn_srv_client *c)
{
    while (!c->dead && c->out_pos < c->out_len) {
        ssize_t w = send(c->fd, c->out + c->out_pos, c->out_len - c->out_pos,
                         MSG_NOSIGNAL | MSG_DONTWAIT);
        if (w > 0) {
            c->out_pos += (size_t)w;
            continue;
        }
        if (w < 0 && errno == EINTR)
            continue;
        if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
            return;
        if (w < 0 && errno != EPIPE && errno != ECONNRESET)
            GN_LOG_WARN("%s: send: %s", c->name, strerror(errno));
        c->dead = 1;
    }
    if (c->out_pos == c->out_len) {
        c->out_pos = c->out_len = 0;
        if (c->out_cap > 65536) { /* give a burst's memory back */
            free(c->out);
            c->out = NULL;
            c->out_cap = 0;
        }
        if (c->closing)
            c->dead = 1;
    }
}
