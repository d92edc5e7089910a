/* test_server.c — the control server against the fake core over a real Unix socket (and
 * 127.0.0.1 TCP): the banner and the socket's mode, every request class good and bad
 * answered exactly once with its id, STATUS fields (NAN left out, never null), SUBMIT
 * handing the plan text and start_at to the core, ERROR for garbage, unknown classes,
 * bad fields and over-long lines, recovery after each, pipelined and byte-at-a-time
 * requests, a half-closed client still answered, a client that sends only garbage
 * dropped, and WATCH delivering the core's events only to watchers. */
#include "core_msg.h"
#include "srvtest.h"

#include <math.h>
#include <stdlib.h>
#include <sys/stat.h>

static char tmp[] = "/tmp/gn-test-server-XXXXXX";
static char sock[256];

static const char *msg_of(const json_t *m)
{
    const char *s = json_string_value(json_object_get(m, "message"));
    return s ? s : "";
}

static void test_banner_and_mode(void)
{
    struct stat st;
    CHECK(stat(sock, &st) == 0 && S_ISSOCK(st.st_mode));
    CHECK_MSG((st.st_mode & 0777) == 0660, "mode %o", (unsigned)(st.st_mode & 0777));
    raw r;
    CHECK(raw_open(&r, sock, 0) == 0);
    long long id;
    json_t *b = raw_next(&r, 2000, &id);
    CHECK(b && strcmp(gn_proto_class_of(b), "VERSION") == 0 && id == -1);
    CHECK(json_is_string(json_object_get(b, "release")) &&
          strcmp(json_string_value(json_object_get(b, "release")), "test-1.2") == 0);
    CHECK(json_integer_value(json_object_get(b, "proto_major")) == GN_PROTO_MAJOR);
    json_decref(b);
    raw_close(&r);

    gn_client *c = NULL;
    gn_err e = {0};
    CHECK_MSG(gn_client_connect(&c, sock, 2, &e) == 0, "%s", e.msg);
    CHECK(c && strcmp(gn_client_release(c), "test-1.2") == 0);
    gn_client_close(c);
}

/* Every request class, good and refused, over one raw connection: one reply each. */
static void test_requests(srv_thread *t)
{
    raw r;
    CHECK(raw_open(&r, sock, 0) == 0);
    json_decref(raw_next(&r, 2000, NULL)); /* banner */

    json_t *m = raw_ask(&r, "{\"class\":\"STATUS\",\"id\":7}\n", "STATUS", 7, __LINE__);
    CHECK(m && strcmp(json_string_value(json_object_get(m, "state")), "idle") == 0);
    CHECK(m && !json_object_get(m, "run") && !json_object_get(m, "eta_s") &&
          !json_object_get(m, "start_at") && !json_object_get(m, "reason"));
    CHECK(m && json_real_value(json_object_get(m, "clock")) == 12.5);
    json_decref(m);

    /* SUBMIT: the plan reaches the core as compact JSON text, start_at as Unix time. */
    m = raw_ask(&r,
                "{\"class\":\"SUBMIT\",\"id\":8,\"plan\":{ \"sample\": {\"name\":\"grey felt\"},"
                "\"x\":[1,2.5]},\"start_at\":\"2025-03-01T18:00:00Z\"}\n",
                "SUBMITTED", 8, __LINE__);
    CHECK(m && json_integer_value(json_object_get(m, "run")) == 1);
    json_decref(m);
    fake_info fi;
    fake_core_info(t->core, &fi);
    CHECK_MSG(strcmp(fi.last_plan, "{\"sample\":{\"name\":\"grey felt\"},\"x\":[1,2.5]}") == 0,
              "%s", fi.last_plan);
    CHECK(fi.last_plan_len == strlen(fi.last_plan));
    CHECK(fi.last_start_at == 1740852000.0);

    fake_core_progress(t->core, 31, 100, 96000, 3725.5);
    m = raw_ask(&r, "{\"class\":\"STATUS\",\"id\":9}\n", "STATUS", 9, __LINE__);
    CHECK(m && strcmp(json_string_value(json_object_get(m, "state")), "running") == 0);
    CHECK(m && json_integer_value(json_object_get(m, "run")) == 1);
    CHECK(m && json_integer_value(json_object_get(m, "step")) == 31);
    CHECK(m && json_integer_value(json_object_get(m, "steps")) == 100);
    CHECK(m && json_integer_value(json_object_get(m, "samples")) == 96000);
    CHECK(m && json_real_value(json_object_get(m, "eta_s")) == 3725.5);
    CHECK(m && fabs(json_real_value(json_object_get(m, "progress")) - 0.31) < 1e-12);
    CHECK(m && strcmp(json_string_value(json_object_get(m, "start_at")),
                      "2025-03-01T18:00:00Z") == 0);
    CHECK(m && strcmp(json_string_value(json_object_get(m, "current")), "track 32 of 100") == 0);
    json_decref(m);

    m = raw_ask(&r, "{\"class\":\"SUBMIT\",\"id\":10,\"plan\":{}}\n", "ERROR", 10, __LINE__);
    CHECK(m && strstr(msg_of(m), "one run at a time"));
    json_decref(m);

    RAW_ASK(&r, "{\"class\":\"PAUSE\",\"id\":11,\"mode\":\"immediate\"}\n", "OK", 11);
    fake_core_info(t->core, &fi);
    CHECK(fi.last_immediate == 1 && strcmp(fi.state, "paused") == 0);
    m = raw_ask(&r, "{\"class\":\"PAUSE\",\"id\":12}\n", "ERROR", 12, __LINE__);
    CHECK(m && strstr(msg_of(m), "nothing to pause (state paused)"));
    json_decref(m);
    m = raw_ask(&r, "{\"class\":\"STATUS\",\"id\":13}\n", "STATUS", 13, __LINE__);
    CHECK(m && strcmp(json_string_value(json_object_get(m, "reason")), GN_CORE_WHY_PAUSED_NOW) == 0);
    json_decref(m);
    RAW_ASK(&r, "{\"class\":\"RESUME\",\"id\":14}\n", "OK", 14);
    RAW_ASK(&r, "{\"class\":\"RESUME\",\"id\":15}\n", "ERROR", 15);
    RAW_ASK(&r, "{\"class\":\"PAUSE\",\"id\":16,\"mode\":\"deferred\"}\n", "OK", 16);
    fake_core_info(t->core, &fi);
    CHECK(fi.last_immediate == 0);
    RAW_ASK(&r, "{\"class\":\"ABORT\",\"id\":17}\n", "OK", 17);
    RAW_ASK(&r, "{\"class\":\"ABORT\",\"id\":18}\n", "ERROR", 18);

    m = raw_ask(&r, "{\"class\":\"RUNS\",\"id\":19}\n", "RUNS", 19, __LINE__);
    json_t *runs = m ? json_object_get(m, "runs") : NULL;
    CHECK(json_array_size(runs) == 1);
    CHECK(strcmp(json_string_value(json_object_get(json_array_get(runs, 0), "state")),
                 "aborted") == 0);
    json_decref(m);
    fake_core_runs_mode(t->core, 1, 0);
    m = raw_ask(&r, "{\"class\":\"RUNS\",\"id\":20}\n", "ERROR", 20, __LINE__);
    CHECK(m && strstr(msg_of(m), "database is locked"));
    json_decref(m);
    fake_core_runs_mode(t->core, 0, 1); /* a null inside: never sent, an ERROR instead */
    m = raw_ask(&r, "{\"class\":\"RUNS\",\"id\":21}\n", "ERROR", 21, __LINE__);
    CHECK_MSG(m && strstr(msg_of(m), "null"), "%s", msg_of(m));
    json_decref(m);
    fake_core_runs_mode(t->core, 0, 0);

    m = raw_ask(&r, "{\"class\":\"SUBMIT\",\"id\":22,\"plan\":{\"sample\":{\"name\":\"fatal\"}}}\n",
                "ERROR", 22, __LINE__);
    CHECK(m && strstr(msg_of(m), "plan: $.sample.name"));
    json_decref(m);

    RAW_ASK(&r, "{\"class\":\"WATCH\",\"id\":23}\n", "OK", 23);
    RAW_ASK(&r, "{\"class\":\"WATCH\",\"id\":24,\"enable\":false}\n", "OK", 24);

    /* Bad requests: ERROR, with the id when there was a valid one. */
    m = raw_ask(&r, "hello\n", "ERROR", -1, __LINE__);
    CHECK(m && strstr(msg_of(m), "invalid JSON"));
    json_decref(m);
    RAW_ASK(&r, "[1,2]\n", "ERROR", -1);
    RAW_ASK(&r, "{\"id\":5}\n", "ERROR", 5); /* a valid id is echoed */
    m = raw_ask(&r, "{\"class\":\"STATUS\",\"id\":25,\"verbose\":1}\n", "ERROR", 25, __LINE__);
    CHECK(m && strstr(msg_of(m), "$.verbose: unknown key"));
    json_decref(m);
    m = raw_ask(&r, "{\"class\":\"PAUSE\",\"id\":26,\"mode\":\"later\"}\n", "ERROR", 26, __LINE__);
    CHECK(m && strstr(msg_of(m), "$.mode"));
    json_decref(m);
    m = raw_ask(&r, "{\"class\":\"SUBMIT\",\"id\":27,\"plan\":{},\"start_at\":\"2023-02-29T00:00:00Z\"}\n",
                "ERROR", 27, __LINE__);
    CHECK(m && strstr(msg_of(m), "$.start_at"));
    json_decref(m);
    RAW_ASK(&r, "{\"class\":\"SUBMIT\",\"id\":28}\n", "ERROR", 28);
    long long id = -2;
    raw_send(&r, "{\"class\":\"FROB\",\"id\":29}\n");
    m = raw_next(&r, 2000, &id);
    CHECK(m && strcmp(gn_proto_class_of(m), "ERROR") == 0 && (id == 29 || id == -1));
    CHECK(m && strstr(msg_of(m), "unknown request class"));
    json_decref(m);
    raw_send(&r, "{\"class\":\"OK\",\"id\":30}\n");
    m = raw_next(&r, 2000, &id);
    CHECK(m && strcmp(gn_proto_class_of(m), "ERROR") == 0 && strstr(msg_of(m), "not a request"));
    json_decref(m);
    RAW_ASK(&r, "{\"class\":\"STATUS\",\"id\":-3}\n", "ERROR", -1);

    /* Over-long: ERROR without id as soon as it passes the limit; the rest is skipped. */
    size_t big = (size_t)GN_PROTO_MAX_LINE + 100;
    char *line = malloc(big + 2);
    memset(line, 'x', big);
    const char *head = "{\"class\":\"STATUS\",\"id\":31,\"pad\":\"";
    memcpy(line, head, strlen(head));
    line[big] = '\n';
    line[big + 1] = '\0';
    m = raw_ask(&r, line, "ERROR", -1, __LINE__);
    CHECK(m && strstr(msg_of(m), "longer than"));
    json_decref(m);
    free(line);
    RAW_ASK(&r, "{\"class\":\"STATUS\",\"id\":32}\n", "STATUS", 32);

    /* Nothing extra was sent: the next line is the answer to the next request. */
    RAW_ASK(&r, "\r\n\n{\"class\":\"STATUS\",\"id\":33}\r\n", "STATUS", 33);
    raw_close(&r);
}

/* Several requests in one write, and one request a byte at a time. */
static void test_framing(void)
{
    raw r;
    CHECK(raw_open(&r, sock, 0) == 0);
    json_decref(raw_next(&r, 2000, NULL));
    raw_send(&r, "{\"class\":\"STATUS\",\"id\":1}\n{\"class\":\"RESUME\",\"id\":2}\n"
                 "{\"class\":\"WATCH\",\"id\":3,\"enable\":false}\n");
    long long ids[3] = {0, 0, 0};
    const char *want[3] = {"STATUS", "ERROR", "OK"};
    for (int k = 0; k < 3; k++) {
        json_t *m = raw_next(&r, 2000, &ids[k]);
        CHECK(m && strcmp(gn_proto_class_of(m), want[k]) == 0 && ids[k] == k + 1);
        json_decref(m);
    }
    const char *req = "{\"class\":\"STATUS\",\"id\":4}\n";
    for (size_t k = 0; req[k]; k++) {
        raw_sendn(&r, req + k, 1);
        if (k % 7 == 0)
            sleep_ms(1);
    }
    long long id;
    json_t *m = raw_next(&r, 2000, &id);
    CHECK(m && strcmp(gn_proto_class_of(m), "STATUS") == 0 && id == 4);
    json_decref(m);

    /* Half-closed (socat, `echo ... | nc -U`): still answered, then closed. */
    raw_send(&r, "{\"class\":\"STATUS\",\"id\":5}\n{\"class\":\"STATUS\",\"id\":6}");
    shutdown(r.fd, SHUT_WR);
    m = raw_next(&r, 2000, &id);
    CHECK(m && id == 5);
    json_decref(m);
    m = raw_next(&r, 2000, &id);
    CHECK(m == NULL && r.eof); /* the unterminated last line is not a request */
    json_decref(m);
    raw_close(&r);
}

/* Garbage only: dropped after GN_SERVER_MAX_ERRORS; a good request resets the count. */
static void test_garbage(void)
{
    raw r;
    CHECK(raw_open(&r, sock, 0) == 0);
    json_decref(raw_next(&r, 2000, NULL));
    char junk[64 * (GN_SERVER_MAX_ERRORS + 2)];
    size_t n = 0;
    for (int k = 0; k < GN_SERVER_MAX_ERRORS - 1; k++)
        n += (size_t)snprintf(junk + n, sizeof junk - n, "garbage %d\n", k);
    raw_sendn(&r, junk, n);
    RAW_ASK(&r, "{\"class\":\"STATUS\",\"id\":1}\n", "ERROR", -1); /* the first garbage reply */
    int errors = 1, got_status = 0;
    long long id;
    json_t *m;
    while ((m = raw_next(&r, 1000, &id)) != NULL) {
        errors += strcmp(gn_proto_class_of(m), "ERROR") == 0;
        got_status += strcmp(gn_proto_class_of(m), "STATUS") == 0;
        json_decref(m);
        if (got_status)
            break;
    }
    CHECK(errors == GN_SERVER_MAX_ERRORS - 1 && got_status == 1);
    raw_sendn(&r, junk, n); /* 99 more: still below the limit after the reset */
    for (int k = 0; k < GN_SERVER_MAX_ERRORS - 1; k++)
        json_decref(raw_next(&r, 1000, NULL));
    RAW_ASK(&r, "{\"class\":\"STATUS\",\"id\":2}\n", "STATUS", 2);

    raw_sendn(&r, junk, n);
    raw_send(&r, "more garbage\nand more\nand more\n");
    errors = 0;
    int closing_msg = 0;
    while ((m = raw_next(&r, 2000, &id)) != NULL) {
        errors++;
        closing_msg += strstr(msg_of(m), "consecutive protocol errors") != NULL;
        json_decref(m);
    }
    CHECK_MSG(errors == GN_SERVER_MAX_ERRORS + 1 && closing_msg == 1 && r.eof, "%d errors", errors);
    raw_close(&r);
}

/* WATCH: events from the core's fd reach watchers, in order, and nobody else. */
static void test_watch(srv_thread *t)
{
    gn_client *w = NULL, *other = NULL;
    gn_err e = {0};
    json_t *reply = NULL, *ev = NULL;
    CHECK(gn_client_connect(&w, sock, 2, &e) == 0);
    CHECK(gn_client_connect(&other, sock, 2, &e) == 0);
    if (!w || !other)
        return;
    fake_core_push(t->core, gn_proto_event_event(1, "before", NULL)); /* nobody watches yet */
    CHECK(gn_client_request(w, gn_proto_request("STATUS"), &reply, 2, &e) == 0);
    json_decref(reply);
    CHECK(gn_client_request(w, gn_proto_request("WATCH"), &reply, 2, &e) == 0);
    CHECK(reply && strcmp(gn_proto_class_of(reply), "OK") == 0);
    json_decref(reply);
    fake_core_push(t->core, gn_proto_event_progress(1, 5, 100, 4000, 77.5));
    fake_core_push(t->core, gn_proto_event_state(1, "running", "suspended", "lamp out of band"));
    CHECK(gn_client_next_event(w, &ev, 2, &e) == 1);
    CHECK(ev && strcmp(gn_proto_class_of(ev), "PROGRESS") == 0 &&
          json_integer_value(json_object_get(ev, "step")) == 5 &&
          json_real_value(json_object_get(ev, "eta_s")) == 77.5);
    json_decref(ev);
    CHECK(gn_client_next_event(w, &ev, 2, &e) == 1);
    CHECK(ev && strcmp(gn_proto_class_of(ev), "STATE") == 0 &&
          strcmp(json_string_value(json_object_get(ev, "reason")), "lamp out of band") == 0);
    json_decref(ev);
    /* The non-watcher got none of them: its next line is its reply. */
    CHECK(gn_client_request(other, gn_proto_request("STATUS"), &reply, 2, &e) == 0);
    json_decref(reply);
    CHECK(gn_client_next_event(other, &ev, 0.2, &e) == 0);
    /* WATCH off: no more events. */
    json_t *req = gn_proto_request("WATCH");
    json_object_set_new(req, "enable", json_false());
    CHECK(gn_client_request(w, req, &reply, 2, &e) == 0);
    json_decref(reply);
    fake_core_push(t->core, gn_proto_event_event(1, "after", NULL));
    CHECK(gn_client_request(w, gn_proto_request("STATUS"), &reply, 2, &e) == 0);
    json_decref(reply);
    CHECK(gn_client_next_event(w, &ev, 0.2, &e) == 0);
    gn_client_close(w);
    gn_client_close(other);
}

static void test_tcp(void)
{
    srv_thread t;
    gn_err e = {0};
    gn_server_cfg cfg = {.tcp_port = -1};
    CHECK_MSG(srv_start(&t, &cfg, &e) == 0, "%s", e.msg);
    if (!t.s)
        return;
    int port = gn_server_tcp_port(t.s);
    CHECK(port > 0);
    gn_client *c = NULL;
    CHECK_MSG(gn_client_connect_tcp(&c, "127.0.0.1", port, 2, &e) == 0, "%s", e.msg);
    json_t *reply = NULL;
    CHECK(c && gn_client_request(c, gn_proto_request("STATUS"), &reply, 2, &e) == 0);
    CHECK(reply && strcmp(gn_proto_class_of(reply), "STATUS") == 0);
    json_decref(reply);
    gn_client_close(c);
    srv_stop(&t);

    gn_server *s = NULL;
    gn_server_cfg none = {0};
    gn_err_clear(&e);
    CHECK(gn_server_open(&s, NULL, &none, &e) == GN_EINVAL && s == NULL);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    snprintf(sock, sizeof sock, "%s/run/goniod.sock", tmp); /* run/ is created by the server */
    srv_thread t;
    gn_err e = {0};
    gn_server_cfg cfg = {.socket_path = sock, .release = "test-1.2"};
    CHECK_MSG(srv_start(&t, &cfg, &e) == 0, "%s", e.msg);
    if (!t.s)
        return check_done("test_server");
    test_banner_and_mode();
    test_requests(&t);
    test_framing();
    test_garbage();
    test_watch(&t);
    CHECK(srv_wait_clients(&t, 0, 2000));
    srv_stop(&t);
    struct stat st;
    CHECK(stat(sock, &st) != 0); /* close unlinked the socket */
    test_tcp();
    char dir[300];
    snprintf(dir, sizeof dir, "%s/run", tmp);
    rmdir(dir);
    rmdir(tmp);
    return check_done("test_server");
}
