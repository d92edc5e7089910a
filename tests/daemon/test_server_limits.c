/* test_server_limits.c — the control server's limits and its socket file: a watcher that
 * never reads while 10 MB of events stream is dropped, while a reading watcher gets every
 * event and another client's requests stay prompt; max_clients turns the next connection
 * away with an ERROR; a stale socket file is replaced, a live one refused (and left
 * working), a non-socket path left alone, an over-long path refused, and close unlinks
 * only the socket file it created. */
#include "srvtest.h"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>

static char tmp[] = "/tmp/gn-test-srvlim-XXXXXX";

#define FLOOD_EVENTS 10000
#define FLOOD_DETAIL 1000 /* bytes of detail per event: ~10 MB in all */
#define FLOOD_ROUNDS 100
#define FLOOD_BEHIND 1000 /* events the reading watcher may lag: ~1 MB, well inside 4 MiB */

typedef struct reader {
    gn_client *c;
    long events;
    atomic_long flood;
    long long dropped;
    int error;
    pthread_t th;
} reader;

/* A watcher that keeps reading until it has seen the whole flood (or 20 s pass). */
static void *reader_main(void *p)
{
    reader *r = p;
    double end = now_s() + 20;
    while (atomic_load(&r->flood) < FLOOD_EVENTS && now_s() < end) {
        json_t *ev = NULL;
        gn_err e = {0};
        int rc = gn_client_next_event(r->c, &ev, 1, &e);
        if (rc < 0) {
            fprintf(stderr, "reader: %s\n", e.msg);
            r->error = 1;
            break;
        }
        if (rc == 1) {
            r->events++;
            const char *kind = json_string_value(json_object_get(ev, "kind"));
            if (kind && strncmp(kind, "flood ", 6) == 0)
                atomic_fetch_add(&r->flood, 1);
            json_decref(ev);
        }
    }
    r->dropped = gn_client_events_dropped(r->c);
    return NULL;
}

static void test_slow_client(void)
{
    char sock[300];
    snprintf(sock, sizeof sock, "%s/slow.sock", tmp);
    srv_thread t;
    gn_err e = {0};
    gn_server_cfg cfg = {.socket_path = sock};
    CHECK_MSG(srv_start(&t, &cfg, &e) == 0, "%s", e.msg);
    if (!t.s)
        return;
    raw slow;
    CHECK(raw_open(&slow, sock, 4096) == 0);
    json_decref(raw_next(&slow, 2000, NULL));
    RAW_ASK(&slow, "{\"class\":\"WATCH\",\"id\":1}\n", "OK", 1);

    reader rd = {0};
    gn_client *asker = NULL;
    CHECK(gn_client_connect(&rd.c, sock, 2, &e) == 0);
    CHECK(gn_client_connect(&asker, sock, 2, &e) == 0);
    json_t *reply = NULL;
    CHECK(rd.c && gn_client_request(rd.c, gn_proto_request("WATCH"), &reply, 2, &e) == 0);
    json_decref(reply);
    if (!rd.c || !asker)
        return;
    pthread_create(&rd.th, NULL, reader_main, &rd);

    double worst = 0;
    int failed = 0;
    for (int k = 0; k < FLOOD_ROUNDS; k++) {
        fake_core_flood(t.core, FLOOD_EVENTS / FLOOD_ROUNDS, FLOOD_DETAIL);
        double t0 = now_s();
        if (gn_client_request(asker, gn_proto_request("STATUS"), &reply, 5, &e) != 0)
            failed++;
        json_decref(reply);
        double dt = now_s() - t0;
        worst = dt > worst ? dt : worst;
        /* However loaded the machine, the reader stays within ~1 MB of the stream (the
         * slow client falls further behind with every round). */
        long want = (long)(k + 1) * (FLOOD_EVENTS / FLOOD_ROUNDS) - FLOOD_BEHIND;
        for (int w = 0; w < 1000 && atomic_load(&rd.flood) < want; w++)
            sleep_ms(5);
    }
    pthread_join(rd.th, NULL);
    CHECK_MSG(failed == 0, "%d STATUS requests failed: %s", failed, e.msg);
    CHECK_MSG(worst < 1.0, "slowest STATUS took %.3f s during the flood", worst);
    CHECK_MSG(rd.flood == FLOOD_EVENTS && rd.dropped == 0 && !rd.error,
              "reading watcher got %ld of %d flood events (%lld dropped)", atomic_load(&rd.flood),
              FLOOD_EVENTS, rd.dropped);

    /* The one that never read was cut off: what it can still read ends well short. */
    size_t total = 0;
    char buf[65536];
    double end = now_s() + 10;
    for (;;) {
        struct pollfd p = {.fd = slow.fd, .events = POLLIN};
        if (poll(&p, 1, 1000) <= 0 && now_s() > end)
            break;
        ssize_t n = recv(slow.fd, buf, sizeof buf, 0);
        if (n <= 0)
            break;
        total += (size_t)n;
    }
    CHECK_MSG(total < (size_t)FLOOD_EVENTS * FLOOD_DETAIL / 2,
              "the slow client still received %zu bytes", total);
    CHECK(srv_wait_clients(&t, 2, 2000));
    raw_close(&slow);
    gn_client_close(rd.c);
    CHECK(gn_client_request(asker, gn_proto_request("STATUS"), &reply, 2, &e) == 0);
    json_decref(reply);
    gn_client_close(asker);
    srv_stop(&t);
}

static void test_max_clients(void)
{
    char sock[300];
    snprintf(sock, sizeof sock, "%s/max.sock", tmp);
    srv_thread t;
    gn_err e = {0};
    gn_server_cfg cfg = {.socket_path = sock, .max_clients = 3};
    CHECK_MSG(srv_start(&t, &cfg, &e) == 0, "%s", e.msg);
    if (!t.s)
        return;
    raw r[4];
    for (int k = 0; k < 3; k++) {
        CHECK(raw_open(&r[k], sock, 0) == 0);
        json_t *b = raw_next(&r[k], 2000, NULL);
        CHECK(b && strcmp(gn_proto_class_of(b), "VERSION") == 0);
        json_decref(b);
    }
    CHECK(raw_open(&r[3], sock, 0) == 0);
    json_t *m = raw_next(&r[3], 2000, NULL);
    CHECK(m && strcmp(gn_proto_class_of(m), "ERROR") == 0 &&
          strstr(json_string_value(json_object_get(m, "message")), "too many clients"));
    json_decref(m);
    CHECK(raw_next(&r[3], 2000, NULL) == NULL && r[3].eof);
    raw_close(&r[3]);
    /* The client library (gonio status) reports the daemon's refusal, not "expected a
     * VERSION banner". */
    gn_client *c = NULL;
    gn_err ce = {0};
    CHECK(gn_client_connect(&c, sock, 2, &ce) == GN_ESTATE && c == NULL);
    char want[400];
    snprintf(want, sizeof want,
             "%s: the daemon refused the connection: too many clients (3 connected); try again "
             "later",
             sock);
    CHECK_MSG(strcmp(ce.msg, want) == 0, "got '%s'", ce.msg);
    /* The others are unaffected; a freed slot is taken again. */
    RAW_ASK(&r[0], "{\"class\":\"STATUS\",\"id\":1}\n", "STATUS", 1);
    raw_close(&r[1]);
    CHECK(srv_wait_clients(&t, 2, 2000));
    CHECK(raw_open(&r[1], sock, 0) == 0);
    m = raw_next(&r[1], 2000, NULL);
    CHECK(m && strcmp(gn_proto_class_of(m), "VERSION") == 0);
    json_decref(m);
    for (int k = 0; k < 3; k++)
        raw_close(&r[k]);
    srv_stop(&t);
}

/* A socket file with nobody listening, as a killed daemon leaves behind. */
static void make_stale(const char *path)
{
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    struct sockaddr_un sa;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    if (strlen(path) >= sizeof sa.sun_path) {
        close(fd);
        CHECK(!"socket path too long");
        return;
    }
    memcpy(sa.sun_path, path, strlen(path) + 1);
    CHECK(bind(fd, (struct sockaddr *)&sa, sizeof sa) == 0);
    close(fd);
}

static void test_socket_file(void)
{
    char sock[300], file[300];
    snprintf(sock, sizeof sock, "%s/stale.sock", tmp);
    snprintf(file, sizeof file, "%s/notasocket", tmp);
    make_stale(sock);
    struct stat st;
    CHECK(stat(sock, &st) == 0 && S_ISSOCK(st.st_mode));

    srv_thread t;
    gn_err e = {0};
    gn_server_cfg cfg = {.socket_path = sock};
    CHECK_MSG(srv_start(&t, &cfg, &e) == 0, "stale socket not replaced: %s", e.msg);
    if (!t.s)
        return;
    gn_client *c = NULL;
    CHECK(gn_client_connect(&c, sock, 2, &e) == 0);
    gn_client_close(c);

    /* A second daemon on the same socket is refused and leaves the first one working. */
    gn_server *s2 = NULL;
    gn_core *core2 = fake_core_new();
    gn_err_clear(&e);
    CHECK(gn_server_open(&s2, core2, &cfg, &e) == GN_ESTATE && s2 == NULL);
    CHECK_MSG(strstr(e.msg, "another daemon is listening"), "%s", e.msg);
    c = NULL;
    CHECK(gn_client_connect(&c, sock, 2, &e) == 0);
    gn_client_close(c);

    /* Something that is not a socket is never removed. */
    FILE *f = fopen(file, "w");
    fputs("keep me\n", f);
    fclose(f);
    gn_server_cfg fcfg = {.socket_path = file};
    gn_err_clear(&e);
    CHECK(gn_server_open(&s2, core2, &fcfg, &e) == GN_EIO && s2 == NULL);
    CHECK(stat(file, &st) == 0 && S_ISREG(st.st_mode) && st.st_size == 8);
    unlink(file);

    char longp[300];
    memset(longp, 'a', 200);
    longp[0] = '/';
    longp[200] = '\0';
    gn_server_cfg lcfg = {.socket_path = longp};
    gn_err_clear(&e);
    CHECK(gn_server_open(&s2, core2, &lcfg, &e) == GN_EINVAL);
    fake_core_free(core2);

    /* Someone replaced the socket file meanwhile: close leaves the new one alone. */
    CHECK(unlink(sock) == 0);
    make_stale(sock);
    CHECK(stat(sock, &st) == 0);
    ino_t other = st.st_ino;
    srv_stop(&t);
    CHECK(stat(sock, &st) == 0 && st.st_ino == other);
    unlink(sock);

    /* The normal case: close removes its own socket. */
    CHECK_MSG(srv_start(&t, &cfg, &e) == 0, "%s", e.msg);
    srv_stop(&t);
    CHECK(stat(sock, &st) != 0 && errno == ENOENT);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    test_max_clients();
    test_socket_file();
    test_slow_client();
    rmdir(tmp);
    return check_done("test_server_limits");
}
