/* writer.c — the batched sample writer: one prepared INSERT, transactions opened lazily,
 * a durable COMMIT whenever the commit interval has elapsed (or only on request for
 * all-or-nothing imports), and commit-latency statistics for the benchmarks. It counts
 * what it inserts per stream and adds the counts to stream_count inside the transaction,
 * just before its COMMIT (one UPDATE per stream and commit, not a trigger per row). */
#include "store_int.h"

#include <math.h>
#include <sqlite3.h>
#include <stdlib.h>

typedef struct stream_delta {
    int64_t stream, n;
} stream_delta;

struct gn_writer {
    gn_store *s;
    sqlite3_stmt *ins, *count;
    double interval;
    double last_commit;
    gn_writer_stats st;
    stream_delta *delta;            /* samples inserted per stream in the open transaction */
    size_t ndelta, cap_delta, last; /* last: index of the latest stream (runs of one) */
};

/* Count one inserted sample of stream. 0 or GN_ENOMEM. */
static int count_one(gn_writer *w, int64_t stream, gn_err *e)
{
    if (w->last < w->ndelta && w->delta[w->last].stream == stream) {
        w->delta[w->last].n++;
        return 0;
    }
    for (size_t k = 0; k < w->ndelta; k++)
        if (w->delta[k].stream == stream) {
            w->delta[w->last = k].n++;
            return 0;
        }
    if (w->ndelta == w->cap_delta) {
        size_t cap = w->cap_delta ? 2 * w->cap_delta : 16;
        stream_delta *d = realloc(w->delta, cap * sizeof *d);
        if (!d)
            return gn_err_set(e, GN_ENOMEM, "%s: out of memory", w->s->path);
        w->delta = d, w->cap_delta = cap;
    }
    w->delta[w->last = w->ndelta++] = (stream_delta){stream, 1};
    return 0;
}

int gn_writer_flush_counts(gn_writer *w, gn_err *e)
{
    for (size_t k = 0; k < w->ndelta; k++) {
        sqlite3_bind_int64(w->count, 1, w->delta[k].n);
        sqlite3_bind_int64(w->count, 2, w->delta[k].stream);
        int step = sqlite3_step(w->count);
        sqlite3_reset(w->count);
        if (step != SQLITE_DONE)
            return gn_err_set(e, GN_EDB, "%s: count samples of stream %lld: %s", w->s->path,
                              (long long)w->delta[k].stream, sqlite3_errstr(step));
    }
    w->ndelta = 0;
    return 0;
}

void gn_writer_drop_counts(gn_writer *w)
{
    w->ndelta = 0;
}

int gn_writer_open(gn_writer **out, gn_store *s, double commit_interval_s, gn_err *e)
{
    *out = NULL;
    if (s->writer)
        return gn_err_set(e, GN_ESTATE, "%s: a sample writer is already open", s->path);
    gn_writer *w = calloc(1, sizeof *w);
    if (!w)
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", s->path);
    w->s = s;
    w->interval = commit_interval_s;
    if (sqlite3_prepare_v3(s->db,
                           "INSERT INTO sample(stream_id,t,theta,phi,v0,v1,v2,ax1,ax2,ax3,ax4,"
                           "gain,integ,monitor,flags,sigma) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                           -1, SQLITE_PREPARE_PERSISTENT, &w->ins, NULL) != SQLITE_OK ||
        sqlite3_prepare_v3(s->db, "UPDATE stream_count SET n = n + ? WHERE stream_id = ?", -1,
                           SQLITE_PREPARE_PERSISTENT, &w->count, NULL) != SQLITE_OK) {
        int rc = gn_store_fail(s, "prepare sample insert", e);
        sqlite3_finalize(w->ins);
        free(w);
        return rc;
    }
    s->writer = w;
    w->last_commit = gn_store_monotonic();
    *out = w;
    return 0;
}

void gn_sample_init(gn_sample *smp)
{
    smp->stream = 0;
    smp->t = NAN;
    smp->theta = smp->phi = 0;
    smp->v[0] = 0;
    smp->v[1] = smp->v[2] = NAN;
    for (int k = 0; k < 4; k++)
        smp->ax[k] = NAN;
    smp->gain = -1;
    smp->integ = NAN;
    smp->monitor = NAN;
    smp->flags = 0;
    smp->sigma = NAN;
}

static void bind_opt(sqlite3_stmt *st, int k, double v)
{
    if (isnan(v))
        sqlite3_bind_null(st, k);
    else
        sqlite3_bind_double(st, k, v);
}

int gn_writer_put(gn_writer *w, const gn_sample *smp, int64_t *seq, gn_err *e)
{
    int rc;
    if (!gn_store_in_txn(w->s) && (rc = gn_store_begin(w->s, e)))
        return rc;
    if ((rc = count_one(w, smp->stream, e))) /* counted first: no insert goes uncounted */
        return rc;
    sqlite3_stmt *st = w->ins;
    sqlite3_bind_int64(st, 1, smp->stream);
    bind_opt(st, 2, smp->t);
    sqlite3_bind_double(st, 3, smp->theta);
    sqlite3_bind_double(st, 4, smp->phi);
    sqlite3_bind_double(st, 5, smp->v[0]);
    bind_opt(st, 6, smp->v[1]);
    bind_opt(st, 7, smp->v[2]);
    for (int k = 0; k < 4; k++)
        bind_opt(st, 8 + k, smp->ax[k]);
    if (smp->gain < 0)
        sqlite3_bind_null(st, 12);
    else
        sqlite3_bind_int(st, 12, smp->gain);
    bind_opt(st, 13, smp->integ);
    bind_opt(st, 14, smp->monitor);
    sqlite3_bind_int64(st, 15, smp->flags);
    bind_opt(st, 16, smp->sigma);
    int step = sqlite3_step(st);
    sqlite3_reset(st);
    if (step != SQLITE_DONE) {
        w->delta[w->last].n--;
        return gn_err_set(e, GN_EDB, "%s: insert sample (stream %lld): %s", w->s->path,
                          (long long)smp->stream, sqlite3_errstr(step));
    }
    if (seq)
        *seq = sqlite3_last_insert_rowid(w->s->db);
    w->st.rows++;
    if (w->interval > 0 && gn_store_monotonic() - w->last_commit >= w->interval)
        return gn_writer_commit(w, e);
    return 0;
}

int gn_writer_commit(gn_writer *w, gn_err *e)
{
    double t0 = gn_store_monotonic();
    if (gn_store_in_txn(w->s)) {
        int rc = gn_store_commit(w->s, e);
        if (rc)
            return rc;
        double t1 = gn_store_monotonic();
        double dt = t1 - t0;
        w->st.commits++;
        w->st.total_commit_s += dt;
        if (dt > w->st.worst_commit_s)
            w->st.worst_commit_s = dt;
        t0 = t1;
    }
    w->last_commit = t0;
    return 0;
}

void gn_writer_rollback(gn_writer *w)
{
    gn_store_rollback(w->s);
    w->last_commit = gn_store_monotonic();
}

void gn_writer_stats_get(const gn_writer *w, gn_writer_stats *st)
{
    *st = w->st;
}

int gn_writer_close(gn_writer *w, gn_err *e)
{
    if (!w)
        return 0;
    int rc = gn_writer_commit(w, e);
    if (rc) /* what could not be committed is not kept half-counted */
        gn_writer_rollback(w);
    if (w->s->writer == w)
        w->s->writer = NULL;
    sqlite3_finalize(w->ins);
    sqlite3_finalize(w->count);
    free(w->delta);
    free(w);
    return rc;
}
