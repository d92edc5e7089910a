/* wqueue.c — goniod's single store writer: a thread fed by a bounded queue. The
 * sequencer pushes samples, checkpoints, events and state changes and never waits on
 * SQLite (only on a full queue, which holds over a minute of 1 kHz data). The thread
 * appends in one open transaction and commits durably every commit interval; a
 * checkpoint (resume step + last sample id) is written in the transaction that holds the
 * last samples it covers. Synchronous calls run a function on the writer's connection
 * (run and stream creation), so the database has exactly one writer. */
#include "daemon_int.h"

#include <pthread.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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
    size_t cap, head, count;
    int stopping;
    int64_t last_seq;   /* id of the last sample inserted */
    int failed;         /* sticky: the first database error */
    gn_err err;
    long long full_waits;
    sqlite3_stmt *ck, *ev, *st, *disc;
};

static double now_mono(void)
{
    return gn_store_monotonic();
}

static int prep(gn_wq *q, sqlite3_stmt **st, const char *sql, gn_err *e)
{
    if (sqlite3_prepare_v2(gn_store_db(q->s), sql, -1, st, NULL) != SQLITE_OK)
        return gn_err_set(e, GN_EDB, "writer: prepare: %s", sqlite3_errmsg(gn_store_db(q->s)));
    return 0;
}

static int step_done(gn_wq *q, sqlite3_stmt *st, const char *what, gn_err *e)
{
    int r = sqlite3_step(st);
    sqlite3_reset(st);
    if (r != SQLITE_DONE)
        return gn_err_set(e, GN_EDB, "writer: %s: %s", what, sqlite3_errmsg(gn_store_db(q->s)));
    return 0;
}

static int ensure_txn(gn_wq *q, gn_err *e)
{
    return gn_store_in_txn(q->s) ? 0 : gn_store_begin(q->s, e);
}

static int commit(gn_wq *q, gn_err *e)
{
    int rc = gn_writer_commit(q->w, e);
    q->last_commit = now_mono();
    return rc;
}

/* Apply one message on the writer's connection. */
static int apply(gn_wq *q, gn_wq_msg *m, gn_err *e)
{
    int rc = 0;
    char now[32];
    switch (m->kind) {
    case GN_WQ_SAMPLE:
        rc = gn_writer_put(q->w, &m->s, &q->last_seq, e);
        break;
    case GN_WQ_CHECKPOINT:
        if ((rc = ensure_txn(q, e)))
            break;
        gn_store_now_iso(now, sizeof now);
        sqlite3_bind_int64(q->ck, 1, m->step);
        sqlite3_bind_int64(q->ck, 2, q->last_seq);
        sqlite3_bind_text(q->ck, 3, now, -1, SQLITE_TRANSIENT);
        sqlite3_bind_int64(q->ck, 4, m->run);
        rc = step_done(q, q->ck, "checkpoint", e);
        break;
    case GN_WQ_STATE:
        if ((rc = ensure_txn(q, e)))
            break;
        gn_store_now_iso(now, sizeof now);
        sqlite3_bind_text(q->st, 1, m->to, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(q->st, 2, now, -1, SQLITE_TRANSIENT);
        sqlite3_bind_int64(q->st, 3, m->run);
        rc = step_done(q, q->st, "state", e);
        break;
    case GN_WQ_EVENT:
        if ((rc = ensure_txn(q, e)))
            break;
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
        free(m->detail);
        m->detail = NULL;
        break;
    case GN_WQ_DISCARD:
        if ((rc = ensure_txn(q, e)))
            break;
        sqlite3_bind_int64(q->disc, 1, m->run);
        sqlite3_bind_int64(q->disc, 2, m->run);
        rc = step_done(q, q->disc, "discard interrupted step", e);
        break;
    case GN_WQ_CALL: {
        if (!(rc = ensure_txn(q, e)))
            rc = m->fn(q->s, m->arg, &m->sync->err);
        if (!rc)
            rc = commit(q, &m->sync->err);
        pthread_mutex_lock(&q->mu);
        m->sync->rc = rc;
        m->sync->done = 1;
        pthread_cond_broadcast(&q->synced);
        pthread_mutex_unlock(&q->mu);
        return 0; /* the caller gets the error; the writer carries on */
    }
    case GN_WQ_FLUSH: {
        gn_err fe;
        gn_err_clear(&fe);
        rc = commit(q, &fe);
        pthread_mutex_lock(&q->mu);
        m->sync->rc = rc;
        m->sync->err = fe;
        m->sync->done = 1;
        pthread_cond_broadcast(&q->synced);
        pthread_mutex_unlock(&q->mu);
        return rc;
    }
    }
    return rc;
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
            if (q->failed) {
                if (batch[k].kind == GN_WQ_CALL || batch[k].kind == GN_WQ_FLUSH) {
                    pthread_mutex_lock(&q->mu);
                    batch[k].sync->rc = GN_EDB;
                    batch[k].sync->err = q->err;
                    batch[k].sync->done = 1;
                    pthread_cond_broadcast(&q->synced);
                    pthread_mutex_unlock(&q->mu);
                }
                free(batch[k].detail);
                continue;
            }
            if (apply(q, &batch[k], &e)) {
                pthread_mutex_lock(&q->mu);
                q->failed = 1;
                q->err = e;
                pthread_mutex_unlock(&q->mu);
            }
        }
        if (!q->failed && gn_store_in_txn(q->s) && now_mono() - q->last_commit >= q->interval) {
            gn_err e;
            gn_err_clear(&e);
            if (commit(q, &e)) {
                q->failed = 1;
                q->err = e;
            }
        }
        if (stop)
            break;
    }
    if (!q->failed) {
        gn_err e;
        gn_err_clear(&e);
        commit(q, &e);
    }
    free(batch);
    return NULL;
}

int gn_wq_start(gn_wq **out, gn_store *s, size_t cap, double interval, gn_err *e)
{
    *out = NULL;
    gn_wq *q = calloc(1, sizeof *q);
    if (!q || !(q->ring = calloc(cap, sizeof *q->ring))) {
        free(q);
        return gn_err_set(e, GN_ENOMEM, "writer: out of memory");
    }
    q->s = s;
    q->cap = cap;
    q->interval = interval;
    q->last_commit = now_mono();
    int rc;
    if ((rc = gn_writer_open(&q->w, s, 0, e)) ||
        (rc = prep(q, &q->ck, "UPDATE run_state SET step=?, last_seq=?, updated=? WHERE run_id=?", e)) ||
        (rc = prep(q, &q->st, "UPDATE run_state SET state=?, updated=? WHERE run_id=?", e)) ||
        (rc = prep(q, &q->ev, "INSERT INTO event(run_id,t,wall,kind,from_state,to_state,detail) "
                               "VALUES(?,?,?,?,?,?,?)", e)) ||
        (rc = prep(q, &q->disc, "DELETE FROM sample WHERE stream_id IN (SELECT id FROM stream "
                                 "WHERE run_id=?) AND id > (SELECT last_seq FROM run_state "
                                 "WHERE run_id=?)", e))) {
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

int gn_wq_push(gn_wq *q, const gn_wq_msg *m)
{
    pthread_mutex_lock(&q->mu);
    while (q->count == q->cap && !q->failed) {
        q->full_waits++;
        pthread_cond_wait(&q->not_full, &q->mu);
    }
    int failed = q->failed;
    if (!failed) {
        q->ring[(q->head + q->count) % q->cap] = *m;
        q->count++;
        pthread_cond_signal(&q->not_empty);
    }
    pthread_mutex_unlock(&q->mu);
    if (failed && m->kind == GN_WQ_EVENT)
        free(m->detail);
    return failed ? GN_EDB : 0;
}

/* Push a message that carries a sync record and wait until the writer has handled it. */
static int push_wait(gn_wq *q, gn_wq_msg *m, gn_err *e)
{
    struct gn_wq_sync sy = {0, 0, {0, ""}};
    m->sync = &sy;
    pthread_mutex_lock(&q->mu);
    while (q->count == q->cap && !q->failed)
        pthread_cond_wait(&q->not_full, &q->mu);
    if (q->failed) {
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
        gn_err_set(e, sy.rc, "%s", sy.err.msg);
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
    gn_writer_close(q->w, NULL);
    pthread_mutex_destroy(&q->mu);
    pthread_cond_destroy(&q->not_empty);
    pthread_cond_destroy(&q->not_full);
    pthread_cond_destroy(&q->synced);
    free(q->ring);
    free(q);
}
