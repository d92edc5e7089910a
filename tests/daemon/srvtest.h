/* srvtest.h — what the control-server tests share: a gn_server with a fake core polled
 * by its own thread, and a raw client (a plain socket plus gn_lineq) that can send
 * anything, read line by line with a timeout, or stop reading altogether. */
#ifndef GN_SRVTEST_H
#define GN_SRVTEST_H

#include "check.h"
#include "daemon.h"
#include "fake_core.h"
#include "proto.h"

#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

static inline void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static inline double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- a server on its own thread ---- */

typedef struct srv_thread {
    gn_server *s;
    gn_core *core;
    pthread_t th;
    atomic_int stop;
    atomic_int clients; /* gn_server_clients after the last iteration */
    atomic_int poll_errors;
} srv_thread;

static inline void *srv_loop(void *p)
{
    srv_thread *t = p;
    while (!atomic_load(&t->stop)) {
        gn_err e = {0};
        if (gn_server_poll(t->s, 20, &e) != 0) {
            fprintf(stderr, "gn_server_poll: %s\n", e.msg);
            atomic_fetch_add(&t->poll_errors, 1);
        }
        atomic_store(&t->clients, (int)gn_server_clients(t->s));
    }
    return NULL;
}

/* Open a server on cfg with a new fake core and start polling it. 0, or the open error. */
static inline int srv_start(srv_thread *t, const gn_server_cfg *cfg, gn_err *e)
{
    memset(t, 0, sizeof *t);
    t->core = fake_core_new();
    int rc = gn_server_open(&t->s, t->core, cfg, e);
    if (rc) {
        fake_core_free(t->core);
        t->core = NULL;
        return rc;
    }
    pthread_create(&t->th, NULL, srv_loop, t);
    return 0;
}

static inline void srv_stop(srv_thread *t)
{
    if (!t->s)
        return;
    atomic_store(&t->stop, 1);
    pthread_join(t->th, NULL);
    CHECK(atomic_load(&t->poll_errors) == 0);
    gn_server_close(t->s);
    fake_core_free(t->core);
    t->s = NULL;
}

/* Wait up to ms for the server to count n clients. */
static inline int srv_wait_clients(srv_thread *t, int n, int ms)
{
    for (int k = 0; k < ms / 5; k++) {
        if (atomic_load(&t->clients) == n)
            return 1;
        sleep_ms(5);
    }
    return atomic_load(&t->clients) == n;
}

/* ---- the raw client ---- */

typedef struct raw {
    int fd;
    gn_lineq q;
    int eof;
} raw;

/* Connect to the Unix socket path (rcvbuf > 0: that SO_RCVBUF first). 0 or -1. */
static inline int raw_open(raw *r, const char *path, int rcvbuf)
{
    memset(r, 0, sizeof *r);
    gn_lineq_init(&r->q, 0);
    r->fd = socket(AF_UNIX, SOCK_STREAM, 0);
    if (r->fd < 0)
        return -1;
    if (rcvbuf > 0)
        setsockopt(r->fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    struct sockaddr_un sa;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    if (strlen(path) >= sizeof sa.sun_path) {
        close(r->fd);
        r->fd = -1;
        return -1;
    }
    memcpy(sa.sun_path, path, strlen(path) + 1);
    if (connect(r->fd, (struct sockaddr *)&sa, sizeof sa) != 0) {
        close(r->fd);
        r->fd = -1;
        return -1;
    }
    return 0;
}

static inline void raw_close(raw *r)
{
    if (r->fd >= 0)
        close(r->fd);
    r->fd = -1;
    gn_lineq_free(&r->q);
}

/* Send all n bytes (blocking). 0 or -1. */
static inline int raw_sendn(raw *r, const char *buf, size_t n)
{
    size_t off = 0;
    while (off < n) {
        ssize_t w = send(r->fd, buf + off, n - off, MSG_NOSIGNAL);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return -1;
        off += (size_t)w;
    }
    return 0;
}

static inline int raw_send(raw *r, const char *s)
{
    return raw_sendn(r, s, strlen(s));
}

/* The next line as a parsed message within ms (caller owns it); NULL on timeout or EOF
 * (r->eof set) or a line that is not a protocol message. *id = its id or -1. */
static inline json_t *raw_next(raw *r, int ms, long long *id)
{
    double deadline = now_s() + ms / 1e3;
    char buf[65536];
    for (;;) {
        const char *line;
        size_t len;
        gn_err e = {0};
        int rc = gn_lineq_pop(&r->q, &line, &len, &e);
        if (rc == 1) {
            json_t *m;
            int cls;
            long long mid;
            if (gn_proto_parse_message(line, len, &m, &cls, &mid, &e)) {
                fprintf(stderr, "raw: bad line from the server: %s\n", e.msg);
                return NULL;
            }
            if (id)
                *id = mid;
            return m;
        }
        if (rc < 0 || r->eof)
            return NULL;
        int left = (int)((deadline - now_s()) * 1e3);
        if (left <= 0)
            return NULL;
        struct pollfd p = {.fd = r->fd, .events = POLLIN};
        if (poll(&p, 1, left) <= 0)
            continue;
        ssize_t n = recv(r->fd, buf, sizeof buf, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            r->eof = 1;
            continue;
        }
        gn_lineq_feed(&r->q, buf, (size_t)n, &e);
    }
}

/* Send line and take the next message; checks its class and id. Returns it (owned). */
static inline json_t *raw_ask(raw *r, const char *line, const char *want_cls, long long want_id,
                       int lineno)
{
    long long id = -2;
    raw_send(r, line);
    json_t *m = raw_next(r, 3000, &id);
    const char *cls = m ? gn_proto_class_of(m) : NULL;
    CHECK_MSG(m && cls && strcmp(cls, want_cls) == 0 && id == want_id,
              "line %d: sent %.80s: expected %s id %lld, got %s id %lld (%s)", lineno, line,
              want_cls, want_id, cls ? cls : "nothing", id,
              m && json_is_string(json_object_get(m, "message"))
                  ? json_string_value(json_object_get(m, "message"))
                  : "");
    return m;
}

#define RAW_ASK(r, line, cls, id) json_decref(raw_ask((r), (line), (cls), (id), __LINE__))

#endif
