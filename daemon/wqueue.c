/* wqueue.c — goniod's single store writer: a thread fed by a bounded queue. The
 * sequencer pushes samples, checkpoints, events and state changes and never waits on
 * SQLite (only on a full queue, which holds over a minute of 1 kHz data). The thread
 * appends in one open transaction and commits durably every commit interval.
 *
 * What is durable is never guessed: a checkpoint records the highest sample id in the
 * database at the moment it is written, inside the transaction that holds the samples it
 * covers, so a discard after it ("every sample of this run above the checkpoint") removes
 * exactly the samples of the unfinished step, whatever was deleted or skipped before.
 *
 * Another connection holding the write lock (a `gonio import`, a reader upgrading) makes
 * BEGIN fail with SQLITE_BUSY: the writer then retries with back-off while messages wait
 * in the queue; it is "stalled" meanwhile. A sample pushed into a full queue of a stalled
 * writer is refused with GN_EBUSY (the sequencer suspends and re-measures), while state,
 * event and checkpoint messages may use a reserve beyond the sample capacity, so the
 * record of what happened is never lost. Only a non-busy database error is fatal (sticky).
 *
 * Synchronous calls run a function on the writer's connection inside a savepoint — all of
 * it or nothing — and commit, so the database has exactly one writer. */
#define GN_LOG_PREFIX "writer"
#include "daemon_int.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define GN_WQ_RESERVE 1024       /* ring slots beyond the sample capacity, for the record */
#define GN_WQ_STOP_GRACE_S 60.0  /* how long a stopping writer keeps retrying a lock */

struct gn_wq_sync {
    int done, rc;
    gn_err err;
};

struct gn_wq {
    gn_store *s;
    gn_writer *w;
    double interval, last_commit;
    pthread_t th;
    pthread_mutex_t mu;
    pthread_cond_t not_empty, not_full, synced;
    gn_wq_msg *ring;
    size_t cap, data_cap, head, count; /* cap = data_cap + GN_WQ_RESERVE */
    int stopping;
    int failed; /* sticky: the first database error that is not a lock held elsewhere */
    gn_err err;
    int stalled;          /* the writer is waiting for another connection's lock */
    double stalled_since; /* monotonic s */
    long long full_waits, busy_retries, xrec_dropped;
    sqlite3_stmt *ck, *ev, *st, *disc, *mark;
};

static double now_mono(void)
{
    return gn_store_monotonic();
}

static sqlite3 *db_of(gn_wq *q)
{
    return gn_store_db(q->s);
}

/* 1 when the connection's last error is a lock held by another connection. */
static int last_was_busy(gn_wq *q)
{
    int x = sqlite3_extended_errcode(db_of(q)) & 0xff;
    return x == SQLITE_BUSY || x == SQLITE_LOCKED;
}

static int prep(gn_wq *q, sqlite3_stmt **st, const char *sql, gn_err *e)
{
    if (sqlite3_prepare_v2(db_of(q), sql, -1, st, NULL) != SQLITE_OK)
        return gn_err_set(e, GN_EDB, "writer: prepare: %s", sqlite3_errmsg(db_of(q)));
    return 0;
}

static int step_done(gn_wq *q, sqlite3_stmt *st, const char *what, gn_err *e)
{
    int r = sqlite3_step(st);
    sqlite3_reset(st);
    if (r != SQLITE_DONE)
        return gn_err_set(e, GN_EDB, "writer: %s: %s", what, sqlite3_errmsg(db_of(q)));
    return 0;
}

/* Open the write transaction if none is open. GN_EBUSY (nothing done) while another
 * connection holds the write lock past the busy timeout. */
static int ensure_txn(gn_wq *q, gn_err *e)
{
    if (gn_store_in_txn(q->s))
        return 0;
    gn_err be;
    gn_err_clear(&be);
    int rc = gn_store_begin(q->s, &be);
    if (rc && last_was_busy(q))
        return GN_EBUSY;
    if (rc)
        gn_err_set(e, rc, "%s", be.msg);
    return rc;
}

/* Durable commit of what is open. GN_EBUSY (transaction still open) on a lock. */
static int commit(gn_wq *q, gn_err *e)
{
    gn_err ce;
    gn_err_clear(&ce);
    int rc = gn_writer_commit(q->w, &ce);
    if (rc && last_was_busy(q) && gn_store_in_txn(q->s))
        return GN_EBUSY;
    if (rc)
        gn_err_set(e, rc, "%s", ce.msg);
    q->last_commit = now_mono();
    return rc;
}

static void set_failed(gn_wq *q, const gn_err *e)
{
    pthread_mutex_lock(&q->mu);
    if (!q->failed) {
        q->failed = 1;
        q->err = *e;
        if (!q->err.msg[0])
            gn_err_set(&q->err, GN_EDB, "writer: database error");
    }
    pthread_cond_broadcast(&q->not_full);
    pthread_mutex_unlock(&q->mu);
}

static void set_stalled(gn_wq *q, int on)
{
    pthread_mutex_lock(&q->mu);
    if (on && !q->stalled)
        q->stalled_since = now_mono();
    q->stalled = on;
    pthread_cond_broadcast(&q->not_full); /* a producer waiting on a full queue re-checks */
    pthread_mutex_unlock(&q->mu);
}

/* Between retries of a locked database: sleep 10 ms doubling to 1 s. Returns 1 when a
 * stopping writer has waited GN_WQ_STOP_GRACE_S and must give up. */
static int backoff(gn_wq *q, int attempt)
{
    set_stalled(q, 1);
    pthread_mutex_lock(&q->mu);
    q->busy_retries++;
    int give_up = q->stopping && now_mono() - q->stalled_since > GN_WQ_STOP_GRACE_S;
    pthread_mutex_unlock(&q->mu);
    if (give_up)
        return 1;
    double s = fmin(1.0, 0.01 * (double)(1 << (attempt < 7 ? attempt : 7)));
    struct timespec ts = {0, (long)(s * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
    return 0;
}

static void finish_sync(gn_wq *q, gn_wq_msg *m, int rc, const gn_err *e)
{
    pthread_mutex_lock(&q->mu);
    m->sync->rc = rc;
    gn_err_clear(&m->sync->err);
    if (rc)
        m->sync->err = *e;
    m->sync->done = 1;
    pthread_cond_broadcast(&q->synced);
    pthread_mutex_unlock(&q->mu);
}

static int exec_sql(gn_wq *q, const char *sql, gn_err *e)
{
    char *msg = NULL;
    if (sqlite3_exec(db_of(q), sql, NULL, NULL, &msg) == SQLITE_OK)
        return 0;
    gn_err_set(e, GN_EDB, "writer: %s: %s", sql, msg ? msg : sqlite3_errmsg(db_of(q)));
    sqlite3_free(msg);
    return GN_EDB;
}

/* A synchronous call: fn inside a savepoint of the open transaction (its writes land
 * whole or not at all), then a durable commit. Its error goes to the caller only. */
static int apply_call(gn_wq *q, gn_wq_msg *m, gn_err *e)
{
    gn_err ce;
    gn_err_clear(&ce);
    int rc = ensure_txn(q, &ce);
    if (rc == GN_EBUSY)
        return GN_EBUSY; /* nothing done yet: retried */
    if (!rc && !(rc = exec_sql(q, "SAVEPOINT gn_call", &ce))) {
        rc = m->fn(q->s, m->arg, &ce);
        if (rc) {
            gn_err ign;
            gn_err_clear(&ign);
            if (exec_sql(q, "ROLLBACK TO gn_call", &ign) || exec_sql(q, "RELEASE gn_call", &ign)) {
                set_failed(q, &ign); /* the connection is in a state we cannot trust */
            }
        } else if (!(rc = exec_sql(q, "RELEASE gn_call", &ce))) {
            int k = 0;
            while ((rc = commit(q, &ce)) == GN_EBUSY && !backoff(q, k++))
                ;
            if (rc == GN_EBUSY)
                rc = gn_err_set(&ce, GN_EDB, "writer: commit: database locked elsewhere");
            set_stalled(q, 0);
            if (rc)
                set_failed(q, &ce);
        }
    }
    if (rc && !ce.msg[0])
        gn_err_set(&ce, rc, "writer: %s", gn_strerror(rc));
    finish_sync(q, m, rc, &ce);
    (void)e;
    return 0; /* the caller gets the error; the writer carries on */
}

/* Apply one message on the writer's connection. GN_EBUSY means nothing was done and the
 * message is to be applied again once the lock is free. */
static int apply(gn_wq *q, gn_wq_msg *m, gn_err *e)
{
    int rc = 0;
    char now[32];
    if (m->kind == GN_WQ_CALL)
        return apply_call(q, m, e);
    if (m->kind == GN_WQ_FLUSH) {
        gn_err fe;
        gn_err_clear(&fe);
        rc = commit(q, &fe);
        if (rc == GN_EBUSY)
            return rc;
        finish_sync(q, m, rc, &fe);
        if (rc)
            *e = fe;
        return rc;
    }
    if ((rc = ensure_txn(q, e)))
        return rc;
    switch (m->kind) {
    case GN_WQ_SAMPLE:
        rc = gn_writer_put(q->w, &m->s, NULL, e);
        break;
    case GN_WQ_CHECKPOINT:
        gn_store_now_iso(now, sizeof now);
        sqlite3_bind_int64(q->ck, 1, m->step);
        sqlite3_bind_text(q->ck, 2, now, -1, SQLITE_TRANSIENT);
        sqlite3_bind_int64(q->ck, 3, m->run);
        rc = step_done(q, q->ck, "checkpoint", e);
        break;
    case GN_WQ_STATE:
        gn_store_now_iso(now, sizeof now);
        sqlite3_bind_text(q->st, 1, m->to, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(q->st, 2, now, -1, SQLITE_TRANSIENT);
        sqlite3_bind_int64(q->st, 3, m->run);
        rc = step_done(q, q->st, "state", e);
        break;
    case GN_WQ_EVENT:
        gn_store_now_iso(now, sizeof now);
        sqlite3_bind_int64(q->ev, 1, m->run);
        sqlite3_bind_double(q->ev, 2, m->t);
        sqlite3_bind_text(q->ev, 3, now, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(q->ev, 4, m->ev_kind, -1, SQLITE_TRANSIENT);
        if (m->from[0])
            sqlite3_bind_text(q->ev, 5, m->from, -1, SQLITE_TRANSIENT);
        else
            sqlite3_bind_null(q->ev, 5);
        if (m->to[0])
            sqlite3_bind_text(q->ev, 6, m->to, -1, SQLITE_TRANSIENT);
        else
            sqlite3_bind_null(q->ev, 6);
        if (m->detail)
            sqlite3_bind_text(q->ev, 7, m->detail, -1, SQLITE_TRANSIENT);
        else
            sqlite3_bind_null(q->ev, 7);
        rc = step_done(q, q->ev, "event", e);
        break;
    case GN_WQ_DISCARD:
        sqlite3_bind_int64(q->disc, 1, m->run);
        sqlite3_bind_int64(q->disc, 2, m->run);
        rc = step_done(q, q->disc, "discard interrupted step", e);
        break;
    case GN_WQ_XREC: {
        const char *dev = m->detail, *op = dev + strlen(dev) + 1, *req = op + strlen(op) + 1,
                   *res = req + strlen(req) + 1;
        gn_xrec x = {m->t, dev, op, req, res, (int)m->step, m->t_end};
        rc = gn_store_transcript_add(q->s, m->run, &x, 1, e);
        break;
    }
    case GN_WQ_MARK:
        sqlite3_bind_int64(q->mark, 1, (sqlite3_int64)m->s.flags);
        sqlite3_bind_int64(q->mark, 2, m->run);
        sqlite3_bind_int64(q->mark, 3, m->run);
        rc = step_done(q, q->mark, "mark interrupted step", e);
        break;
    }
    return rc;
}

/* Apply m, retrying while the database is locked elsewhere. */
static int apply_retry(gn_wq *q, gn_wq_msg *m, gn_err *e)
{
    for (int k = 0;; k++) {
        gn_err_clear(e);
        int rc = apply(q, m, e);
        if (rc != GN_EBUSY) {
            if (k)
                set_stalled(q, 0);
            return rc;
        }
        if (backoff(q, k)) {
            set_stalled(q, 0);
            return gn_err_set(e, GN_EDB,
                              "writer: the database stayed locked by another connection for "
                              "%.0f s while stopping",
                              GN_WQ_STOP_GRACE_S);
        }
    }
}

/* Answer a sync message once the writer has failed, and free what a message owns. */
static void drop_msg(gn_wq *q, gn_wq_msg *m)
{
    if (m->kind == GN_WQ_CALL || m->kind == GN_WQ_FLUSH) {
        pthread_mutex_lock(&q->mu);
        m->sync->rc = GN_EDB;
        m->sync->err = q->err;
        m->sync->done = 1;
        pthread_cond_broadcast(&q->synced);
        pthread_mutex_unlock(&q->mu);
    }
    free(m->detail);
    m->detail = NULL;
}

static int is_failed(gn_wq *q)
{
    pthread_mutex_lock(&q->mu);
    int f = q->failed;
    pthread_mutex_unlock(&q->mu);
    return f;
}

static void *run(void *arg)
{
    gn_wq *q = arg;
    enum { BATCH = 1024 };
    gn_wq_msg *batch = malloc(BATCH * sizeof *batch);
    for (;;) {
        pthread_mutex_lock(&q->mu);
        while (q->count == 0 && !q->stopping) {
            int pending = gn_store_in_txn(q->s);
            if (pending && now_mono() - q->last_commit >= q->interval)
                break;
            struct timespec ts;
            clock_gettime(CLOCK_REALTIME, &ts);
            ts.tv_nsec += 50 * 1000000L;
            if (ts.tv_nsec >= 1000000000L)
                ts.tv_sec++, ts.tv_nsec -= 1000000000L;
            pthread_cond_timedwait(&q->not_empty, &q->mu, &ts);
        }
        size_t n = 0;
        while (q->count && n < BATCH && batch) {
            batch[n++] = q->ring[q->head];
            q->head = (q->head + 1) % q->cap;
            q->count--;
        }
        int stop = q->stopping && q->count == 0;
        pthread_cond_broadcast(&q->not_full);
        pthread_mutex_unlock(&q->mu);
        for (size_t k = 0; k < n; k++) {
            gn_err e;
            gn_err_clear(&e);
            if (is_failed(q)) {
                drop_msg(q, &batch[k]);
                continue;
            }
            if (apply_retry(q, &batch[k], &e))
                set_failed(q, &e);
            free(batch[k].detail);
            batch[k].detail = NULL;
        }
        if (!is_failed(q) && gn_store_in_txn(q->s) && now_mono() - q->last_commit >= q->interval) {
            gn_err e;
            gn_err_clear(&e);
            int rc = commit(q, &e); /* a lock elsewhere: the next round tries again */
            if (rc && rc != GN_EBUSY)
                set_failed(q, &e);
        }
        if (stop)
            break;
    }
    if (!is_failed(q)) {
        gn_err e;
        gn_err_clear(&e);
        int rc, k = 0;
        while ((rc = commit(q, &e)) == GN_EBUSY && !backoff(q, k++))
            gn_err_clear(&e);
        if (rc)
            GN_LOG_ERR("writer: last commit failed: %s", rc == GN_EBUSY ? "database locked" : e.msg);
    }
    free(batch);
    return NULL;
}

int gn_wq_start(gn_wq **out, gn_store *s, size_t cap, double interval, gn_err *e)
{
    *out = NULL;
    gn_wq *q = calloc(1, sizeof *q);
    if (!q || !(q->ring = calloc(cap + GN_WQ_RESERVE, sizeof *q->ring))) {
        free(q);
        return gn_err_set(e, GN_ENOMEM, "writer: out of memory");
    }
    q->s = s;
    q->data_cap = cap;
    q->cap = cap + GN_WQ_RESERVE;
    q->interval = interval;
    q->last_commit = now_mono();
    int rc;
    if ((rc = gn_writer_open(&q->w, s, 0, e)) ||
        (rc = prep(q, &q->ck,
                   "UPDATE run_state SET step=?, last_seq=(SELECT coalesce(max(id),0) FROM sample), "
                   "updated=? WHERE run_id=?",
                   e)) ||
        (rc = prep(q, &q->st, "UPDATE run_state SET state=?, updated=? WHERE run_id=?", e)) ||
        (rc = prep(q, &q->ev, "INSERT INTO event(run_id,t,wall,kind,from_state,to_state,detail) "
                               "VALUES(?,?,?,?,?,?,?)", e)) ||
        (rc = prep(q, &q->disc, "DELETE FROM sample WHERE stream_id IN (SELECT id FROM stream "
                                 "WHERE run_id=?) AND id > (SELECT last_seq FROM run_state "
                                 "WHERE run_id=?)", e)) ||
        (rc = prep(q, &q->mark, "UPDATE sample SET flags=flags|? WHERE stream_id IN (SELECT id "
                                 "FROM stream WHERE run_id=?) AND id > (SELECT last_seq FROM "
                                 "run_state WHERE run_id=?)", e))) {
        sqlite3_finalize(q->ck);
        sqlite3_finalize(q->st);
        sqlite3_finalize(q->ev);
        sqlite3_finalize(q->disc);
        sqlite3_finalize(q->mark);
        gn_writer_close(q->w, NULL);
        free(q->ring);
        free(q);
        return rc;
    }
    pthread_mutex_init(&q->mu, NULL);
    pthread_cond_init(&q->not_empty, NULL);
    pthread_cond_init(&q->not_full, NULL);
    pthread_cond_init(&q->synced, NULL);
    if (pthread_create(&q->th, NULL, run, q)) {
        gn_writer_close(q->w, NULL);
        free(q->ring);
        free(q);
        return gn_err_set(e, GN_ENOMEM, "writer: cannot start thread");
    }
    *out = q;
    return 0;
}

/* Lock held: wait for room for m. Samples fit in data_cap and are refused (GN_EBUSY) when
 * the queue is full while the writer is stalled on a lock; the record (everything else)
 * may use the reserve and waits. GN_EDB once the writer failed. */
static int wait_room(gn_wq *q, const gn_wq_msg *m)
{
    int data = m->kind == GN_WQ_SAMPLE || m->kind == GN_WQ_XREC;
    size_t limit = data ? q->data_cap : q->cap;
    while (q->count >= limit && !q->failed) {
        if (data && q->stalled)
            return GN_EBUSY;
        q->full_waits++;
        pthread_cond_wait(&q->not_full, &q->mu);
    }
    return q->failed ? GN_EDB : 0;
}

int gn_wq_push(gn_wq *q, const gn_wq_msg *m)
{
    pthread_mutex_lock(&q->mu);
    int rc = wait_room(q, m);
    if (!rc) {
        q->ring[(q->head + q->count) % q->cap] = *m;
        q->count++;
        pthread_cond_signal(&q->not_empty);
    }
    pthread_mutex_unlock(&q->mu);
    if (rc && (m->kind == GN_WQ_EVENT || m->kind == GN_WQ_XREC))
        free(m->detail);
    return rc;
}

int gn_wq_push_xrec(gn_wq *q, int64_t run, const gn_xrec *x)
{
    size_t n[4] = {strlen(x->device) + 1, strlen(x->op) + 1, strlen(x->request) + 1,
                   strlen(x->response) + 1};
    char *b = malloc(n[0] + n[1] + n[2] + n[3]);
    if (!b)
        return GN_ENOMEM;
    memcpy(b, x->device, n[0]);
    memcpy(b + n[0], x->op, n[1]);
    memcpy(b + n[0] + n[1], x->request, n[2]);
    memcpy(b + n[0] + n[1] + n[2], x->response, n[3]);
    gn_wq_msg m = {.kind = GN_WQ_XREC, .run = run, .t = x->t, .t_end = x->t_end, .step = x->rc,
                   .detail = b};
    int rc = gn_wq_push(q, &m);
    if (rc == GN_EBUSY) {
        pthread_mutex_lock(&q->mu);
        q->xrec_dropped++;
        pthread_mutex_unlock(&q->mu);
    }
    return rc;
}

/* Push a message that carries a sync record and wait until the writer has handled it. */
static int push_wait(gn_wq *q, gn_wq_msg *m, gn_err *e)
{
    struct gn_wq_sync sy = {0, 0, {0, "", ""}};
    m->sync = &sy;
    pthread_mutex_lock(&q->mu);
    if (wait_room(q, m)) {
        gn_err_set(e, GN_EDB, "%s", q->err.msg);
        pthread_mutex_unlock(&q->mu);
        return GN_EDB;
    }
    q->ring[(q->head + q->count) % q->cap] = *m;
    q->count++;
    pthread_cond_signal(&q->not_empty);
    while (!sy.done)
        pthread_cond_wait(&q->synced, &q->mu);
    pthread_mutex_unlock(&q->mu);
    if (sy.rc)
        gn_err_set(e, sy.rc, "%s", sy.err.msg[0] ? sy.err.msg : gn_strerror(sy.rc));
    return sy.rc;
}

int gn_wq_call(gn_wq *q, int (*fn)(gn_store *s, void *arg, gn_err *e), void *arg, gn_err *e)
{
    gn_wq_msg m = {.kind = GN_WQ_CALL, .fn = fn, .arg = arg};
    return push_wait(q, &m, e);
}

int gn_wq_flush(gn_wq *q, gn_err *e)
{
    gn_wq_msg m = {.kind = GN_WQ_FLUSH};
    return push_wait(q, &m, e);
}

int gn_wq_failed(gn_wq *q, gn_err *e)
{
    pthread_mutex_lock(&q->mu);
    int f = q->failed;
    if (f)
        gn_err_set(e, GN_EDB, "%s", q->err.msg);
    pthread_mutex_unlock(&q->mu);
    return f;
}

void gn_wq_backlog(gn_wq *q, gn_wq_info *info)
{
    pthread_mutex_lock(&q->mu);
    info->queued = q->count;
    info->capacity = q->data_cap;
    info->stalled = q->stalled;
    info->stalled_s = q->stalled ? now_mono() - q->stalled_since : 0;
    info->busy_retries = q->busy_retries;
    info->full_waits = q->full_waits;
    info->xrec_dropped = q->xrec_dropped;
    pthread_mutex_unlock(&q->mu);
}

void gn_wq_stop(gn_wq *q)
{
    if (!q)
        return;
    pthread_mutex_lock(&q->mu);
    q->stopping = 1;
    pthread_cond_signal(&q->not_empty);
    pthread_mutex_unlock(&q->mu);
    pthread_join(q->th, NULL);
    sqlite3_finalize(q->ck);
    sqlite3_finalize(q->st);
    sqlite3_finalize(q->ev);
    sqlite3_finalize(q->disc);
    sqlite3_finalize(q->mark);
    gn_writer_close(q->w, NULL);
    pthread_mutex_destroy(&q->mu);
    pthread_cond_destroy(&q->not_empty);
    pthread_cond_destroy(&q->not_full);
    pthread_cond_destroy(&q->synced);
    free(q->ring);
    free(q);
}
