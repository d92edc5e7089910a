/* test_wqueue.c — the store writer thread (daemon/wqueue.c) on its own, against a real
 * session database: checkpoints name what is durable (a discard after a skip, and after a
 * restart of the writer, removes exactly the unfinished step's samples), a synchronous
 * call lands whole or not at all with its own message, an 8 s write lock held by another
 * connection delays the writer without failing it, and a full queue of a stalled writer
 * refuses samples (GN_EBUSY) while the record (checkpoints, events) still gets in. Counts
 * are of rows the test itself pushed, so each expectation is plain arithmetic. */
#include "check.h"
#include "daemon_int.h"
#include "db_util.h"

#include <pthread.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-wq-XXXXXX";

typedef struct mk {
    int64_t run, stream;
} mk;

/* On the writer's connection: one goniod run with one primary stream. */
static int make_run(gn_store *s, void *arg, gn_err *e)
{
    mk *m = arg;
    gn_run_new rn = {.origin = "goniod", .sample_name = "wq", .state = "running"};
    int rc = gn_store_run_create(s, &rn, &m->run, e);
    gn_stream_new sn = {.run = m->run, .kind = "primary", .quantity = "raw", .channels = 1,
                        .hemisphere = 'r'};
    return rc ? rc : gn_store_stream_create(s, &sn, &m->stream, e);
}

/* Creates a run and then fails, as a half-done submission would. */
static int make_run_then_fail(gn_store *s, void *arg, gn_err *e)
{
    mk *m = arg;
    gn_run_new rn = {.origin = "goniod", .sample_name = "half", .state = "running"};
    int rc = gn_store_run_create(s, &rn, &m->run, e);
    if (rc)
        return rc;
    return gn_err_set(e, GN_EINVAL, "stream 3 of 4: made-up failure for the test");
}

static void push_samples(gn_wq *q, int64_t stream, int n, double t0)
{
    for (int k = 0; k < n; k++) {
        gn_wq_msg m = {.kind = GN_WQ_SAMPLE};
        gn_sample_init(&m.s);
        m.s.stream = stream;
        m.s.t = t0 + k;
        m.s.v[0] = k;
        CHECK(gn_wq_push(q, &m) == 0);
    }
}

static void push_kind(gn_wq *q, int kind, int64_t run, long step)
{
    gn_wq_msg m = {.kind = kind, .run = run, .step = step};
    CHECK(gn_wq_push(q, &m) == 0);
}

static long long count(const char *db, int64_t run)
{
    char sql[200];
    snprintf(sql, sizeof sql,
             "SELECT count(*) FROM sample WHERE stream_id IN (SELECT id FROM stream WHERE "
             "run_id=%lld)",
             (long long)run);
    return db_scalar(db, sql);
}

/* A skip after a discard, then an interrupted step: only the completed steps stay. Then a
 * new writer (a restarted daemon) skips and discards: still only the completed steps. */
static void stale_checkpoint(void)
{
    char db[300];
    snprintf(db, sizeof db, "%s/ck.db", tmp);
    gn_err e;
    gn_err_clear(&e);
    gn_store *s;
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    gn_wq *q;
    CHECK(gn_wq_start(&q, s, 4096, 0.05, &e) == 0);
    mk m = {0, 0};
    CHECK_MSG(gn_wq_call(q, make_run, &m, &e) == 0, "%s", e.msg);
    push_samples(q, m.stream, 10, 0);          /* step 0: completed */
    push_kind(q, GN_WQ_CHECKPOINT, m.run, 1);
    push_samples(q, m.stream, 20, 100);        /* step 1: faults, the plan skips it */
    push_kind(q, GN_WQ_DISCARD, m.run, 0);
    push_kind(q, GN_WQ_CHECKPOINT, m.run, 2);
    push_samples(q, m.stream, 30, 200);        /* step 2: interrupted (pause --immediate) */
    push_kind(q, GN_WQ_DISCARD, m.run, 0);
    CHECK(gn_wq_flush(q, &e) == 0);
    CHECK_MSG(count(db, m.run) == 10, "%lld samples after skip + interrupted step, 10 expected",
              count(db, m.run));
    push_samples(q, m.stream, 7, 300);         /* step 2 again: completed */
    push_kind(q, GN_WQ_CHECKPOINT, m.run, 3);
    CHECK(gn_wq_flush(q, &e) == 0);
    gn_wq_stop(q);
    CHECK(count(db, m.run) == 17);

    /* The daemon restarts: a fresh writer skips step 3 and then discards step 4. */
    CHECK(gn_wq_start(&q, s, 4096, 0.05, &e) == 0);
    push_kind(q, GN_WQ_DISCARD, m.run, 0);
    push_kind(q, GN_WQ_CHECKPOINT, m.run, 4);
    push_samples(q, m.stream, 5, 400);
    push_kind(q, GN_WQ_DISCARD, m.run, 0);
    CHECK(gn_wq_flush(q, &e) == 0);
    CHECK_MSG(count(db, m.run) == 17, "%lld samples after a restart's skip, 17 expected",
              count(db, m.run));
    /* A flagged interrupted step: its samples stay, marked. */
    push_samples(q, m.stream, 4, 500);
    gn_wq_msg mark = {.kind = GN_WQ_MARK, .run = m.run};
    mark.s.flags = GN_SAMPLE_INCOMPLETE;
    CHECK(gn_wq_push(q, &mark) == 0);
    push_kind(q, GN_WQ_CHECKPOINT, m.run, 5);
    CHECK(gn_wq_flush(q, &e) == 0);
    gn_wq_stop(q);
    gn_store_close(s);
    CHECK(count(db, m.run) == 21);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample WHERE flags & 8") == 4);
    CHECK(db_scalar(db, "SELECT step FROM run_state") == 5);
    CHECK(db_ok(db));
}

/* A failing call leaves nothing behind, and its own message reaches the caller. */
static void call_all_or_nothing(void)
{
    char db[300];
    snprintf(db, sizeof db, "%s/call.db", tmp);
    gn_err e;
    gn_err_clear(&e);
    gn_store *s;
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    gn_wq *q;
    CHECK(gn_wq_start(&q, s, 4096, 0.05, &e) == 0);
    mk m = {0, 0};
    CHECK(gn_wq_call(q, make_run, &m, &e) == 0);
    push_samples(q, m.stream, 3, 0); /* queued before the failing call, in the same batch */
    mk h = {0, 0};
    int rc = gn_wq_call(q, make_run_then_fail, &h, &e);
    CHECK(rc == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "made-up failure") != NULL, "message: '%s'", e.msg);
    gn_err_clear(&e);
    CHECK(gn_wq_failed(q, &e) == 0); /* the writer carries on */
    push_samples(q, m.stream, 2, 10);
    CHECK(gn_wq_flush(q, &e) == 0);
    gn_wq_stop(q);
    gn_store_close(s);
    CHECK_MSG(db_scalar(db, "SELECT count(*) FROM run") == 1, "%lld runs",
              db_scalar(db, "SELECT count(*) FROM run"));
    CHECK(db_scalar(db, "SELECT count(*) FROM run WHERE sample_name='half'") == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM run_state") == 1);
    CHECK(count(db, m.run) == 5);
}

/* 8 s of another connection's lock (past SQLite's 5 s busy timeout): the writer waits,
 * nothing fails, nothing is lost. With a small queue, samples are refused while stalled,
 * the record is not. */
static void busy(void)
{
    char db[300];
    snprintf(db, sizeof db, "%s/busy.db", tmp);
    gn_err e;
    gn_err_clear(&e);
    gn_store *s;
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    gn_wq *q;
    CHECK(gn_wq_start(&q, s, 256, 0.05, &e) == 0);
    mk m = {0, 0};
    CHECK(gn_wq_call(q, make_run, &m, &e) == 0);
    push_samples(q, m.stream, 50, 0);
    push_kind(q, GN_WQ_CHECKPOINT, m.run, 1);
    CHECK(gn_wq_flush(q, &e) == 0);

    db_holder h = {db, 8.0, 0};
    pthread_t th;
    pthread_create(&th, NULL, db_hold_lock, &h);
    db_wait_locked(&h);
    /* Push until the queue refuses: the writer holds one batch, the ring the rest. */
    int accepted = 0, refused = 0;
    for (int k = 0; k < 5000 && !refused; k++) {
        gn_wq_msg sm = {.kind = GN_WQ_SAMPLE};
        gn_sample_init(&sm.s);
        sm.s.stream = m.stream;
        sm.s.t = 1000 + k;
        int rc = gn_wq_push(q, &sm);
        if (rc == 0)
            accepted++;
        else if (rc == GN_EBUSY)
            refused = 1;
        else
            CHECK_MSG(0, "push: %d", rc);
        if (k % 100 == 99) { /* give the writer time to find the lock */
            struct timespec ts = {0, 20000000};
            nanosleep(&ts, NULL);
        }
    }
    CHECK_MSG(refused, "a full queue of a stalled writer refused no sample (%d accepted)",
              accepted);
    gn_wq_info wi;
    gn_wq_backlog(q, &wi);
    CHECK(wi.stalled == 1);
    CHECK(wi.queued >= wi.capacity);
    /* The record still gets in while samples are refused. */
    push_kind(q, GN_WQ_CHECKPOINT, m.run, 2);
    CHECK(__atomic_load_n(&h.locked, __ATOMIC_ACQUIRE) == 1); /* still held: 8 s */
    CHECK_MSG(gn_wq_flush(q, &e) == 0, "flush after the lock: %s", e.msg);
    pthread_join(th, NULL);
    gn_err_clear(&e);
    CHECK_MSG(gn_wq_failed(q, &e) == 0, "writer failed: %s", e.msg);
    gn_wq_backlog(q, &wi);
    CHECK(wi.stalled == 0 && wi.busy_retries > 0);
    gn_wq_stop(q);
    gn_store_close(s);
    CHECK_MSG(count(db, m.run) == 50 + accepted, "%lld samples, %d expected", count(db, m.run),
              50 + accepted);
    CHECK(db_scalar(db, "SELECT step FROM run_state") == 2);
    CHECK(db_ok(db));
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    stale_checkpoint();
    call_all_or_nothing();
    busy();
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_wqueue");
}
