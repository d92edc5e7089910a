/* test_wqueue_fail.c — the store writer thread once a database error (not a lock held
 * elsewhere) has stopped it: the error is sticky and reported with sqlite's reason by
 * gn_wq_failed, every later push, flush and call is refused with that message, messages
 * already queued are dropped (a waiting call is answered, not left hanging), what was
 * committed before stays, and the writer still stops cleanly. Two ways in: a sample of a
 * stream that does not exist, and an event of a run that does not exist (foreign keys).
 * Also the backlog figures of an idle writer. */
#include "check.h"
#include "daemon_int.h"
#include "db_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-wqfail-XXXXXX";

typedef struct mk {
    int64_t run, stream;
} mk;

static int make_run(gn_store *s, void *arg, gn_err *e)
{
    mk *m = arg;
    gn_run_new rn = {.origin = "goniod", .sample_name = "wqf", .state = "running"};
    int rc = gn_store_run_create(s, &rn, &m->run, e);
    gn_stream_new sn = {.run = m->run, .kind = "primary", .quantity = "raw", .channels = 1};
    return rc ? rc : gn_store_stream_create(s, &sn, &m->stream, e);
}

static int count_runs(gn_store *s, void *arg, gn_err *e)
{
    (void)e;
    *(long long *)arg = 1;
    (void)s;
    return 0;
}

static void sample(gn_wq *q, int64_t stream, double t, int want)
{
    gn_wq_msg m = {.kind = GN_WQ_SAMPLE};
    gn_sample_init(&m.s);
    m.s.stream = stream;
    m.s.t = t;
    CHECK(gn_wq_push(q, &m) == want);
}

/* Start a writer on db with one run; *m gets its ids. */
static gn_wq *start(const char *db, gn_store **s, mk *m)
{
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_store_open(s, db, GN_STORE_RW, &e) == 0);
    gn_wq *q = NULL;
    CHECK(gn_wq_start(&q, *s, 64, 0.05, &e) == 0);
    CHECK(gn_wq_call(q, make_run, m, &e) == 0);
    return q;
}

static void after_failure(gn_wq *q, const char *want_prefix, const char *db, int64_t stream)
{
    gn_err e;
    gn_err_clear(&e);
    /* Sticky, with sqlite's reason. */
    int failed = 0;
    for (int k = 0; k < 400 && !failed; k++) {
        failed = gn_wq_failed(q, &e);
        if (!failed)
            usleep(5000);
    }
    CHECK(failed == 1);
    CHECK_MSG(strncmp(e.msg, want_prefix, strlen(want_prefix)) == 0 && strstr(e.msg, "constraint failed"),
              "'%s'", e.msg);
    char msg[GN_ERR_MSG_MAX];
    snprintf(msg, sizeof msg, "%s", e.msg);
    /* Everything after is refused with the same message. */
    sample(q, stream, 99, GN_EDB);
    gn_wq_msg ev = {.kind = GN_WQ_EVENT, .run = 1, .t = 1};
    snprintf(ev.ev_kind, sizeof ev.ev_kind, "late");
    ev.detail = strdup("{\"x\":1}"); /* freed by the refused push */
    CHECK(gn_wq_push(q, &ev) == GN_EDB);
    gn_err_clear(&e);
    CHECK(gn_wq_flush(q, &e) == GN_EDB);
    CHECK_MSG(strcmp(e.msg, msg) == 0, "'%s' vs '%s'", e.msg, msg);
    gn_err_clear(&e);
    long long called = 0;
    CHECK(gn_wq_call(q, count_runs, &called, &e) == GN_EDB && called == 0);
    CHECK_MSG(strcmp(e.msg, msg) == 0, "'%s' vs '%s'", e.msg, msg);
    (void)db;
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    char db[256];
    gn_err e;
    gn_err_clear(&e);

    /* 1. A sample of a stream that does not exist, after 10 good ones were flushed. */
    snprintf(db, sizeof db, "%s/a.db", tmp);
    gn_store *s;
    mk m = {0, 0};
    gn_wq *q = start(db, &s, &m);
    gn_wq_info info;
    gn_wq_backlog(q, &info);
    CHECK(info.capacity == 64 && info.stalled == 0 && info.stalled_s == 0);
    CHECK(info.busy_retries == 0);
    for (int k = 0; k < 10; k++)
        sample(q, m.stream, k, 0);
    CHECK(gn_wq_flush(q, &e) == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample") == 10);
    sample(q, 9999, 10, 0); /* accepted into the queue; the writer fails on it */
    /* A call queued right behind it is answered either way (dropped or refused). */
    long long called = 0;
    int rc = gn_wq_call(q, count_runs, &called, &e);
    CHECK(rc == GN_EDB && called == 0);
    CHECK_MSG(strstr(e.msg, "insert sample (stream 9999)") != NULL, "'%s'", e.msg);
    gn_err_clear(&e);
    char want[400];
    snprintf(want, sizeof want, "%s: insert sample (stream 9999): ", db);
    after_failure(q, want, db, m.stream);
    gn_wq_stop(q);
    gn_store_close(s);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample") == 10); /* the flushed ones stay */
    CHECK(db_ok(db));

    /* 2. An event of a run that does not exist, with samples queued behind it that are
     * dropped (never written). */
    snprintf(db, sizeof db, "%s/b.db", tmp);
    q = start(db, &s, &m);
    gn_wq_msg ev = {.kind = GN_WQ_EVENT, .run = 424242, .t = 3};
    snprintf(ev.ev_kind, sizeof ev.ev_kind, "note");
    snprintf(ev.from, sizeof ev.from, "a");
    snprintf(ev.to, sizeof ev.to, "b");
    ev.detail = strdup("{\"why\":\"test\"}");
    CHECK(gn_wq_push(q, &ev) == 0);
    for (int k = 0; k < 5; k++) {
        gn_wq_msg x = {.kind = GN_WQ_SAMPLE};
        gn_sample_init(&x.s);
        x.s.stream = m.stream;
        x.s.t = k;
        int r = gn_wq_push(q, &x); /* 0 while queued, GN_EDB once the writer failed */
        CHECK(r == 0 || r == GN_EDB);
    }
    after_failure(q, "writer: event: ", db, m.stream);
    gn_wq_stop(q);
    gn_store_close(s);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample") == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM event") == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM run") == 1); /* the call before committed */
    CHECK(db_ok(db));

    /* 3. The record of a healthy writer: an event with and without from/to/detail, a
     * state, a checkpoint; all there after stop. */
    snprintf(db, sizeof db, "%s/c.db", tmp);
    q = start(db, &s, &m);
    gn_wq_msg a = {.kind = GN_WQ_EVENT, .run = m.run, .t = 1.5};
    snprintf(a.ev_kind, sizeof a.ev_kind, "plain");
    CHECK(gn_wq_push(q, &a) == 0);
    gn_wq_msg b = {.kind = GN_WQ_EVENT, .run = m.run, .t = 2.5};
    snprintf(b.ev_kind, sizeof b.ev_kind, "state");
    snprintf(b.from, sizeof b.from, "running");
    snprintf(b.to, sizeof b.to, "paused");
    b.detail = strdup("{\"reason\":\"r\"}");
    CHECK(gn_wq_push(q, &b) == 0);
    gn_wq_msg st = {.kind = GN_WQ_STATE, .run = m.run};
    snprintf(st.to, sizeof st.to, "paused");
    CHECK(gn_wq_push(q, &st) == 0);
    for (int k = 0; k < 3; k++)
        sample(q, m.stream, k, 0);
    gn_wq_msg ck = {.kind = GN_WQ_CHECKPOINT, .run = m.run, .step = 17};
    CHECK(gn_wq_push(q, &ck) == 0);
    gn_wq_stop(q); /* drains and commits */
    gn_store_close(s);
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='plain' AND from_state IS NULL "
                        "AND to_state IS NULL AND detail IS NULL AND t=1.5") == 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='state' AND from_state='running' "
                        "AND to_state='paused' AND json_extract(detail,'$.reason')='r'") == 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM run_state WHERE state='paused' AND step=17 AND "
                        "last_seq=3") == 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample") == 3);

    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_wqueue_fail");
}
