/* test_proto_client.c — the client library against a scripted server thread on a
 * socketpair (and on a real Unix socket and 127.0.0.1 TCP): banner check (wrong major,
 * not a banner, silence), request/reply matched by id with events interleaved and late
 * replies dropped, ERROR replies, requests refused before sending, timeouts, the server
 * closing mid-reply or without replying, over-long replies and recovery, a big request
 * while the server floods events, the bounded event queue, connect errors. */
#include "check.h"
#include "proto.h"

#include <errno.h>
#include <netinet/in.h>
#include <pthread.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#define BANNER "{\"class\":\"VERSION\",\"release\":\"0.1.0\",\"proto_major\":1,\"proto_minor\":0}\n"

/* ---- the scripted server ---- */

typedef struct srv srv;
struct srv {
    int fd, listen_fd;
    void (*script)(srv *);
    gn_lineq q;
    int fail;          /* the script saw something wrong (checked after join) */
    long long ids[16]; /* ids of the requests it read */
    int nreq;
    pthread_t th;
};

static void srv_send(srv *s, const char *str)
{
    size_t n = strlen(str), off = 0;
    while (off < n) {
        ssize_t w = send(s->fd, str + off, n - off, MSG_NOSIGNAL);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return; /* the client went away; some scripts expect that */
        off += (size_t)w;
    }
}

/* The next request line, validated as goniod would; NULL at EOF. */
static json_t *srv_request(srv *s)
{
    char buf[65536];
    for (;;) {
        const char *line;
        size_t len;
        gn_err e = {0};
        int rc = gn_lineq_pop(&s->q, &line, &len, &e);
        if (rc == 1) {
            json_t *m;
            int cls;
            long long id;
            if (gn_proto_parse_request(line, len, &m, &cls, &id, &e)) {
                fprintf(stderr, "server: bad request: %s\n", e.msg);
                s->fail++;
                return NULL;
            }
            if (s->nreq < 16)
                s->ids[s->nreq] = id;
            s->nreq++;
            return m;
        }
        if (rc < 0) {
            s->fail++;
            return NULL;
        }
        ssize_t n = recv(s->fd, buf, sizeof buf, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return NULL;
        gn_lineq_feed(&s->q, buf, (size_t)n, &e);
    }
}

static void srv_wait_eof(srv *s)
{
    json_t *m;
    while ((m = srv_request(s)) != NULL)
        json_decref(m);
}

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static void *srv_main(void *p)
{
    srv *s = p;
    if (s->listen_fd >= 0) {
        s->fd = accept(s->listen_fd, NULL, NULL);
        if (s->fd < 0) {
            s->fail++;
            return NULL;
        }
    }
    s->script(s);
    close(s->fd);
    return NULL;
}

/* Start script on one end of a socketpair; returns the client's end. */
static int srv_start(srv *s, void (*script)(srv *))
{
    int sv[2];
    memset(s, 0, sizeof *s);
    s->listen_fd = -1;
    s->script = script;
    gn_lineq_init(&s->q, 0);
    if (socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0)
        return -1;
    s->fd = sv[0];
    pthread_create(&s->th, NULL, srv_main, s);
    return sv[1];
}

static void srv_join(srv *s)
{
    pthread_join(s->th, NULL);
    gn_lineq_free(&s->q);
    CHECK_MSG(s->fail == 0, "server script saw %d problem(s)", s->fail);
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Connect a client to a fresh server running script. */
static gn_client *client_for(srv *s, void (*script)(srv *), gn_err *e)
{
    gn_client *c = NULL;
    int fd = srv_start(s, script);
    CHECK(fd >= 0);
    int rc = gn_client_connect_fd(&c, fd, "test.sock", 2, e);
    CHECK_MSG(rc == 0, "%s", e->msg);
    return c;
}

static const char *cls_of(json_t *m)
{
    const char *c = gn_proto_class_of(m);
    return c ? c : "(none)";
}

/* ---- scripts and the tests that drive them ---- */

static void script_interleaved(srv *s)
{
    srv_send(s, BANNER);
    json_t *m = srv_request(s); /* STATUS */
    s->fail += !m || strcmp(cls_of(m), "STATUS") != 0;
    json_decref(m);
    srv_send(s, "{\"class\":\"STATE\",\"run\":1,\"from\":\"idle\",\"to\":\"running\"}\n"
                "{\"class\":\"PROGRESS\",\"run\":1,\"step\":1,\"steps\":9,\"samples\":10}\r\n"
                "{\"class\":\"STATUS\",\"id\":99,\"state\":\"stale\"}\n"
                "{\"class\":\"FUTURE\",\"n\":1}\n"
                "{\"class\":\"STATUS\",\"id\":1,\"state\":\"running\"}\n");
    m = srv_request(s); /* WATCH */
    s->fail += !m || !json_is_true(json_object_get(m, "enable"));
    json_decref(m);
    srv_send(s, "{\"class\":\"O"); /* reply split across writes */
    sleep_ms(20);
    srv_send(s, "K\",\"id\":2}\n{\"class\":\"EVENT\",\"run\":1,\"kind\":\"dark\"}\n");
    srv_wait_eof(s);
}

static void test_interleaved(void)
{
    srv s;
    gn_err e = {0};
    gn_client *c = client_for(&s, script_interleaved, &e);
    if (!c)
        return;
    CHECK(strcmp(gn_client_release(c), "0.1.0") == 0 && gn_client_proto_minor(c) == 0);
    CHECK(gn_client_fd(c) >= 0);
    json_t *r;
    CHECK_MSG(gn_client_request(c, gn_proto_request("STATUS"), &r, 2, &e) == 0, "%s", e.msg);
    CHECK(r && json_integer_value(json_object_get(r, "id")) == 1);
    CHECK(r && strcmp(json_string_value(json_object_get(r, "state")), "running") == 0);
    json_decref(r);
    CHECK_MSG(gn_client_request(c, gn_proto_request("WATCH"), &r, 2, &e) == 0, "%s", e.msg);
    CHECK(r && strcmp(cls_of(r), "OK") == 0 && json_integer_value(json_object_get(r, "id")) == 2);
    json_decref(r);
    const char *want[] = {"STATE", "PROGRESS", "FUTURE", "EVENT"};
    for (int k = 0; k < 4; k++) {
        json_t *ev = NULL;
        CHECK_MSG(gn_client_next_event(c, &ev, 2, &e) == 1, "%s", e.msg);
        CHECK_MSG(ev && strcmp(cls_of(ev), want[k]) == 0, "event %d: %s", k, cls_of(ev));
        json_decref(ev);
    }
    json_t *ev = (json_t *)1;
    double t0 = now_s();
    CHECK(gn_client_next_event(c, &ev, 0.05, &e) == 0 && ev == NULL);
    CHECK(now_s() - t0 >= 0.04);
    CHECK(gn_client_next_event(c, &ev, 0, &e) == 0);
    CHECK(gn_client_events_dropped(c) == 0);
    gn_client_close(c);
    srv_join(&s);
    CHECK(s.nreq == 2 && s.ids[0] == 1 && s.ids[1] == 2);
}

static const char *banner_text;
static void script_banner(srv *s)
{
    if (banner_text)
        srv_send(s, banner_text);
    srv_wait_eof(s);
}

static void test_banner(void)
{
    struct {
        const char *banner;
        int rc;
        const char *msg;
    } cases[] = {
        {"{\"class\":\"VERSION\",\"release\":\"2.0\",\"proto_major\":2,\"proto_minor\":1}\n",
         GN_ESTATE, "test.sock: the daemon speaks protocol 2.1, this client 1.0"},
        {"{\"class\":\"VERSION\",\"release\":\"0\",\"proto_major\":0,\"proto_minor\":9}\n",
         GN_ESTATE, "test.sock: the daemon speaks protocol 0.9"},
        {"{\"class\":\"STATUS\",\"state\":\"idle\"}\n", GN_EFORMAT,
         "test.sock: expected a VERSION banner, got class STATUS"},
        /* A daemon at its client limit answers with an ERROR: its message is the error. */
        {"{\"class\":\"ERROR\",\"message\":\"too many clients (8 connected); try again "
         "later\"}\n",
         GN_ESTATE,
         "test.sock: the daemon refused the connection: too many clients (8 connected); try "
         "again later"},
        {"{\"class\":\"ERROR\",\"message\":\"no\\u001b[2J\"}\n", GN_ESTATE,
         "test.sock: the daemon refused the connection: no\\x1b[2J"},
        {"{\"class\":\"ERROR\"}\n", GN_EFORMAT, "test.sock: expected a VERSION banner, got class ERROR"},
        {"SSH-2.0-OpenSSH_9.2\r\n", GN_EFORMAT,
         "test.sock: the daemon sent a malformed message: $:"},
        {"{\"class\":\"VERSION\",\"release\":\"0.1.0\",\"proto_major\":1}\n", GN_EFORMAT,
         "test.sock: banner $.proto_minor: expected an integer"},
        {"{\"class\":\"VERSION\",\"release\":\"0.1.0\",\"proto_major\":\"1\",\"proto_minor\":0}\n",
         GN_EFORMAT, "test.sock: banner $.proto_major: expected an integer"},
        {"{\"class\":\"VERSION\",\"proto_major\":1,\"proto_minor\":0}\n", GN_EFORMAT,
         "test.sock: banner $.release: expected a string"},
        {"{\"class\":\"VERSION\",\"release\":\"0.1.0\",\"proto_major\":1,\"proto_minor\":3}\n", 0,
         ""},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        srv s;
        gn_err e = {0};
        gn_client *c = (gn_client *)1;
        banner_text = cases[k].banner;
        int fd = srv_start(&s, script_banner);
        int rc = gn_client_connect_fd(&c, fd, "test.sock", 2, &e);
        CHECK_MSG(rc == cases[k].rc, "case %zu: rc %d %s", k, rc, e.msg);
        CHECK_MSG(strncmp(e.msg, cases[k].msg, strlen(cases[k].msg)) == 0, "case %zu: %s", k,
                  e.msg);
        if (rc == 0) {
            CHECK(gn_client_proto_minor(c) == 3); /* a newer minor is fine */
            gn_client_close(c);
        } else {
            CHECK(c == NULL);
        }
        srv_join(&s);
    }
}

static void script_silent(srv *s)
{
    srv_wait_eof(s);
}

static void script_close_now(srv *s)
{
    (void)s;
}

static void test_no_banner(void)
{
    srv s;
    gn_err e = {0};
    gn_client *c;
    int fd = srv_start(&s, script_silent);
    double t0 = now_s();
    CHECK(gn_client_connect_fd(&c, fd, "test.sock", 0.2, &e) == GN_EIO);
    double dt = now_s() - t0;
    CHECK_MSG(dt >= 0.18 && dt < 2, "%g s", dt);
    CHECK_MSG(strcmp(e.msg, "test.sock: no banner from the daemon in time") == 0, "%s", e.msg);
    srv_join(&s);

    gn_err_clear(&e);
    fd = srv_start(&s, script_close_now);
    CHECK(gn_client_connect_fd(&c, fd, "test.sock", 2, &e) == GN_EIO);
    CHECK_MSG(strcmp(e.msg, "test.sock: the daemon closed the connection") == 0, "%s", e.msg);
    srv_join(&s);
}

static void script_late(srv *s)
{
    srv_send(s, BANNER);
    json_t *a = srv_request(s); /* id 1: no answer until request 2 arrives */
    json_t *b = srv_request(s);
    s->fail += !a || !b;
    json_decref(a);
    json_decref(b);
    srv_send(s, "{\"class\":\"STATUS\",\"id\":1,\"state\":\"late\"}\n"
                "{\"class\":\"RUNS\",\"id\":2,\"runs\":[]}\n");
    srv_wait_eof(s);
}

static void test_timeout_and_late_reply(void)
{
    srv s;
    gn_err e = {0};
    gn_client *c = client_for(&s, script_late, &e);
    if (!c)
        return;
    json_t *r = (json_t *)1;
    double t0 = now_s();
    CHECK(gn_client_request(c, gn_proto_request("STATUS"), &r, 0.2, &e) == GN_EIO && r == NULL);
    double dt = now_s() - t0;
    CHECK_MSG(dt >= 0.18 && dt < 2, "%g s", dt);
    CHECK_MSG(strcmp(e.msg, "test.sock: no reply to STATUS within 0.2 s") == 0, "%s", e.msg);
    gn_err_clear(&e);
    CHECK_MSG(gn_client_request(c, gn_proto_request("RUNS"), &r, 2, &e) == 0, "%s", e.msg);
    CHECK(r && strcmp(cls_of(r), "RUNS") == 0 && json_is_array(json_object_get(r, "runs")));
    json_decref(r);
    json_t *ev;
    CHECK(gn_client_next_event(c, &ev, 0, &e) == 0); /* the late reply was not an event */
    gn_client_close(c);
    srv_join(&s);
}

static void script_close_mid(srv *s)
{
    srv_send(s, BANNER);
    json_decref(srv_request(s));
    srv_send(s, "{\"class\":\"STATE\",\"run\":1}\n{\"class\":\"STATUS\",\"id\":1,\"sta");
}

static void script_close_no_reply(srv *s)
{
    srv_send(s, BANNER);
    json_decref(srv_request(s));
}

static void test_server_closes(void)
{
    srv s;
    gn_err e = {0};
    gn_client *c = client_for(&s, script_close_mid, &e);
    if (!c)
        return;
    json_t *r;
    CHECK(gn_client_request(c, gn_proto_request("STATUS"), &r, 2, &e) == GN_EIO && !r);
    CHECK_MSG(strcmp(e.msg, "test.sock: the daemon closed the connection in the middle of a "
                            "message") == 0,
              "%s", e.msg);
    srv_join(&s);
    gn_err_clear(&e);
    double t0 = now_s();
    CHECK(gn_client_request(c, gn_proto_request("STATUS"), &r, 2, &e) == GN_EIO);
    CHECK(now_s() - t0 < 1);
    CHECK(strstr(e.msg, "closed the connection") != NULL);
    /* the event that came before the close is still delivered, then the close again */
    json_t *ev;
    gn_err_clear(&e);
    CHECK(gn_client_next_event(c, &ev, 2, &e) == 1 && strcmp(cls_of(ev), "STATE") == 0);
    json_decref(ev);
    CHECK(gn_client_next_event(c, &ev, 2, &e) == GN_EIO && !ev);
    gn_client_close(c);

    gn_err_clear(&e);
    c = client_for(&s, script_close_no_reply, &e);
    if (!c)
        return;
    CHECK(gn_client_request(c, gn_proto_request("ABORT"), &r, 2, &e) == GN_EIO);
    CHECK_MSG(strcmp(e.msg, "test.sock: the daemon closed the connection") == 0, "%s", e.msg);
    gn_client_close(c);
    srv_join(&s);
}

static void script_oversized(srv *s)
{
    srv_send(s, BANNER);
    json_decref(srv_request(s));
    size_t n = GN_PROTO_MAX_LINE + 100;
    char *big = malloc(n + 64);
    int h = snprintf(big, 64, "{\"class\":\"STATUS\",\"id\":1,\"pad\":\"");
    memset(big + h, 'x', n - (size_t)h);
    snprintf(big + n, 64, "\"}\n");
    srv_send(s, big);
    free(big);
    json_decref(srv_request(s));
    srv_send(s, "{\"class\":\"OK\",\"id\":2}\n");
    srv_wait_eof(s);
}

static void test_oversized_reply(void)
{
    srv s;
    gn_err e = {0};
    gn_client *c = client_for(&s, script_oversized, &e);
    if (!c)
        return;
    json_t *r;
    CHECK(gn_client_request(c, gn_proto_request("STATUS"), &r, 5, &e) == GN_ERANGE && !r);
    CHECK_MSG(strcmp(e.msg, "test.sock: the daemon sent a line longer than 1048576 bytes "
                            "(discarded)") == 0,
              "%s", e.msg);
    gn_err_clear(&e); /* the connection recovers at the next line */
    CHECK_MSG(gn_client_request(c, gn_proto_request("RESUME"), &r, 5, &e) == 0, "%s", e.msg);
    CHECK(r && strcmp(cls_of(r), "OK") == 0);
    json_decref(r);
    gn_client_close(c);
    srv_join(&s);
}

static void script_errors(srv *s)
{
    srv_send(s, BANNER);
    json_t *m = srv_request(s); /* the bad PAUSE never arrives: the good one is first */
    s->fail += !m || strcmp(cls_of(m), "PAUSE") != 0 ||
               strcmp(json_string_value(json_object_get(m, "mode")), "immediate") != 0;
    json_decref(m);
    srv_send(s, "{\"class\":\"ERROR\",\"id\":2,\"message\":\"no run to pause\"}\n");
    json_decref(srv_request(s));
    srv_send(s, "{\"class\":\"ERROR\",\"message\":\"line was not JSON\"}\n");
    json_decref(srv_request(s));
    srv_send(s, "{\"class\":\"OK\",\"id\":\"four\"}\n");
    srv_wait_eof(s);
}

static void test_error_replies(void)
{
    srv s;
    gn_err e = {0};
    gn_client *c = client_for(&s, script_errors, &e);
    if (!c)
        return;
    json_t *r, *req = gn_proto_request("PAUSE");
    json_object_set_new(req, "mode", json_string("later"));
    CHECK(gn_client_request(c, req, &r, 2, &e) == GN_EFORMAT && !r);
    CHECK_MSG(strcmp(e.msg, "test.sock: request not sent: $.mode: expected \"deferred\" or "
                            "\"immediate\", got \"later\"") == 0,
              "%s", e.msg);
    gn_err_clear(&e);
    req = gn_proto_request("PAUSE");
    json_object_set_new(req, "mode", json_string("immediate"));
    CHECK(gn_client_request(c, req, &r, 2, &e) == GN_ESTATE && !r);
    CHECK_MSG(strcmp(e.msg, "test.sock: PAUSE refused: no run to pause") == 0, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_client_request(c, gn_proto_request("STATUS"), &r, 2, &e) == GN_ESTATE);
    CHECK_MSG(strcmp(e.msg, "test.sock: STATUS refused: line was not JSON") == 0, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_client_request(c, gn_proto_request("RUNS"), &r, 2, &e) == GN_EFORMAT);
    CHECK_MSG(strncmp(e.msg, "test.sock: the daemon sent a malformed message: $.id:", 53) == 0,
              "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_client_request(c, NULL, &r, 2, &e) == GN_ENOMEM);
    gn_err_clear(&e);
    req = json_pack("{s:s,s:n}", "class", "STATUS", "x");
    CHECK(gn_client_request(c, req, &r, 2, &e) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "$.x: null is never sent") != NULL, "%s", e.msg);
    gn_client_close(c);
    srv_join(&s);
    CHECK(s.nreq == 3 && s.ids[0] == 2 && s.ids[1] == 3 && s.ids[2] == 4);
}

#define FLOOD 3000
static void script_big_submit(srv *s)
{
    srv_send(s, BANNER);
    /* flood events while the client is busy sending a big plan: neither side may block */
    char ev[128];
    for (int k = 0; k < FLOOD; k++) {
        snprintf(ev, sizeof ev, "{\"class\":\"PROGRESS\",\"run\":1,\"step\":%d,\"steps\":9}\n", k);
        srv_send(s, ev);
    }
    json_t *m = srv_request(s);
    json_t *plan = json_object_get(m, "plan");
    s->fail += !m || strlen(json_string_value(json_object_get(plan, "blob"))) != 900000;
    json_decref(m);
    srv_send(s, "{\"class\":\"SUBMITTED\",\"id\":1,\"run\":7}\n");
    srv_wait_eof(s);
}

static void test_big_request_with_flood(void)
{
    srv s;
    gn_err e = {0};
    gn_client *c = client_for(&s, script_big_submit, &e);
    if (!c)
        return;
    char *blob = malloc(900001);
    memset(blob, 'b', 900000);
    blob[900000] = '\0';
    json_t *req = gn_proto_request("SUBMIT");
    json_object_set_new(req, "plan", json_pack("{s:s}", "blob", blob));
    free(blob);
    json_t *r;
    CHECK_MSG(gn_client_request(c, req, &r, 10, &e) == 0, "%s", e.msg);
    CHECK(r && json_integer_value(json_object_get(r, "run")) == 7);
    json_decref(r);
    int n = 0, order = 0;
    json_t *ev;
    while (gn_client_next_event(c, &ev, 0, &e) == 1) {
        order += json_integer_value(json_object_get(ev, "step")) == n;
        n++;
        json_decref(ev);
    }
    CHECK_MSG(n == FLOOD && order == FLOOD, "%d events, %d in order", n, order);
    gn_client_close(c);
    srv_join(&s);

    /* and a request over the line limit is refused locally */
    gn_err_clear(&e);
    banner_text = BANNER;
    c = client_for(&s, script_banner, &e);
    if (!c)
        return;
    blob = malloc(GN_PROTO_MAX_LINE + 1);
    memset(blob, 'b', GN_PROTO_MAX_LINE);
    blob[GN_PROTO_MAX_LINE] = '\0';
    req = gn_proto_request("SUBMIT");
    json_object_set_new(req, "plan", json_pack("{s:s}", "blob", blob));
    free(blob);
    CHECK(gn_client_request(c, req, &r, 2, &e) == GN_ERANGE);
    CHECK_MSG(strstr(e.msg, "request not sent: SUBMIT message") != NULL, "%s", e.msg);
    gn_client_close(c);
    srv_join(&s);
    CHECK(s.nreq == 0);
}

static void script_overflow(srv *s)
{
    srv_send(s, BANNER);
    json_decref(srv_request(s));
    char ev[96];
    for (int k = 0; k < GN_CLIENT_MAX_EVENTS + 10; k++) {
        snprintf(ev, sizeof ev, "{\"class\":\"EVENT\",\"run\":1,\"kind\":\"k\",\"n\":%d}\n", k);
        srv_send(s, ev);
    }
    srv_send(s, "{\"class\":\"OK\",\"id\":1}\n");
    srv_wait_eof(s);
}

static void test_event_overflow(void)
{
    srv s;
    gn_err e = {0};
    gn_client *c = client_for(&s, script_overflow, &e);
    if (!c)
        return;
    json_t *r, *ev;
    CHECK_MSG(gn_client_request(c, gn_proto_request("WATCH"), &r, 5, &e) == 0, "%s", e.msg);
    json_decref(r);
    CHECK(gn_client_events_dropped(c) == 10);
    CHECK(gn_client_next_event(c, &ev, 0, &e) == 1);
    CHECK(json_integer_value(json_object_get(ev, "n")) == 10); /* the oldest went first */
    json_decref(ev);
    gn_client_close(c);
    srv_join(&s);
}

static void script_one_status(srv *s)
{
    srv_send(s, BANNER);
    json_decref(srv_request(s));
    srv_send(s, "{\"class\":\"STATUS\",\"id\":1,\"state\":\"idle\"}\n");
    srv_wait_eof(s);
}

static void check_one_status(gn_client *c)
{
    gn_err e = {0};
    json_t *r;
    CHECK_MSG(gn_client_request(c, gn_proto_request("STATUS"), &r, 2, &e) == 0, "%s", e.msg);
    CHECK(r && strcmp(json_string_value(json_object_get(r, "state")), "idle") == 0);
    json_decref(r);
    gn_client_close(c);
}

static void test_unix_socket(void)
{
    char dir[] = "/tmp/gn_proto_test_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char path[128];
    snprintf(path, sizeof path, "%s/goniod.sock", dir);
    struct sockaddr_un sa = {.sun_family = AF_UNIX};
    memcpy(sa.sun_path, path, strlen(path) + 1); /* well under sizeof sun_path */
    int lfd = socket(AF_UNIX, SOCK_STREAM, 0);
    CHECK(bind(lfd, (struct sockaddr *)&sa, sizeof sa) == 0 && listen(lfd, 4) == 0);
    srv s;
    memset(&s, 0, sizeof s);
    s.listen_fd = lfd;
    s.script = script_one_status;
    gn_lineq_init(&s.q, 0);
    pthread_create(&s.th, NULL, srv_main, &s);
    gn_client *c = NULL;
    gn_err e = {0};
    CHECK_MSG(gn_client_connect(&c, path, 2, &e) == 0, "%s", e.msg);
    if (c)
        check_one_status(c);
    srv_join(&s);
    close(lfd);
    unlink(path);

    /* nobody listening: the path and a hint */
    gn_err_clear(&e);
    CHECK(gn_client_connect(&c, path, 1, &e) == GN_EIO && c == NULL);
    CHECK_MSG(strncmp(e.msg, path, strlen(path)) == 0 && strstr(e.msg, "is goniod running?"), "%s",
              e.msg);
    rmdir(dir);
    char longp[200];
    memset(longp, 'p', sizeof longp - 1);
    longp[sizeof longp - 1] = '\0';
    gn_err_clear(&e);
    CHECK(gn_client_connect(&c, longp, 1, &e) == GN_EINVAL);
    gn_err_clear(&e);
    CHECK(gn_client_connect(&c, "", 1, &e) == GN_EINVAL);
}

static void test_tcp(void)
{
    int lfd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in sa = {.sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    socklen_t sl = sizeof sa;
    CHECK(bind(lfd, (struct sockaddr *)&sa, sizeof sa) == 0 && listen(lfd, 4) == 0);
    CHECK(getsockname(lfd, (struct sockaddr *)&sa, &sl) == 0);
    int port = ntohs(sa.sin_port);
    srv s;
    memset(&s, 0, sizeof s);
    s.listen_fd = lfd;
    s.script = script_one_status;
    gn_lineq_init(&s.q, 0);
    pthread_create(&s.th, NULL, srv_main, &s);
    gn_client *c = NULL;
    gn_err e = {0};
    CHECK_MSG(gn_client_connect_tcp(&c, "127.0.0.1", port, 2, &e) == 0, "%s", e.msg);
    if (c)
        check_one_status(c);
    srv_join(&s);
    close(lfd); /* now nothing listens on port */

    char name[64];
    snprintf(name, sizeof name, "127.0.0.1:%d: connect:", port);
    gn_err_clear(&e);
    CHECK(gn_client_connect_tcp(&c, "127.0.0.1", port, 1, &e) == GN_EIO && c == NULL);
    CHECK_MSG(strncmp(e.msg, name, strlen(name)) == 0, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_client_connect_tcp(&c, "127.0.0.1", 0, 1, &e) == GN_EINVAL);
    gn_err_clear(&e);
    CHECK(gn_client_connect_tcp(&c, "no-such-host.invalid", 4000, 1, &e) == GN_EIO);
    CHECK_MSG(strncmp(e.msg, "no-such-host.invalid:4000: ", 27) == 0, "%s", e.msg);
}

static void test_infinite_timeout(void)
{
    srv s;
    gn_err e = {0};
    gn_client *c = NULL;
    int fd = srv_start(&s, script_one_status);
    CHECK_MSG(gn_client_connect_fd(&c, fd, "test.sock", -1, &e) == 0, "%s", e.msg);
    json_t *r;
    if (c) {
        CHECK(gn_client_request(c, gn_proto_request("STATUS"), &r, -1, &e) == 0);
        json_decref(r);
        gn_client_close(c);
    }
    srv_join(&s);
    gn_client_close(NULL);
}

int main(void)
{
    test_interleaved();
    test_banner();
    test_no_banner();
    test_timeout_and_late_reply();
    test_server_closes();
    test_oversized_reply();
    test_error_replies();
    test_big_request_with_flood();
    test_event_overflow();
    test_unix_socket();
    test_tcp();
    test_infinite_timeout();
    return check_done("test_proto_client");
}
