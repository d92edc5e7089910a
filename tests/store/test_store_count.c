/* test_store_count.c — per-stream sample counts (schema 2): gn_store_runs,
 * gn_store_streams and gn_store_run_count equal a count of the sample table after
 * batched inserts, a rolled-back batch, the daemon's raw DELETE of an interrupted step,
 * a run deletion and on a read-only connection; a version-1 database is migrated with
 * its existing samples counted; gn_store_run_finish builds the sample index and recounts
 * (repairing rows written past the writer), idempotently. */
#include "check.h"
#include "db_util.h"
#include "store.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static char dir[] = "/tmp/gn-test-count-XXXXXX";
static char db[128];

static int64_t listed_run(gn_store *s, int64_t run)
{
    gn_run_info ri;
    gn_err e;
    gn_err_clear(&e);
    return gn_store_run_get(s, run, &ri, &e) ? -1 : ri.samples;
}

static int sum_stream(void *ctx, const gn_stream_info *si)
{
    *(int64_t *)ctx += si->samples;
    return 0;
}

static int64_t listed_streams(gn_store *s, int64_t run)
{
    int64_t n = 0;
    gn_err e;
    gn_err_clear(&e);
    return gn_store_streams(s, run, sum_stream, &n, &e) ? -1 : n;
}

static long long true_count(int64_t run)
{
    char sql[160];
    snprintf(sql, sizeof sql,
             "SELECT count(*) FROM sample x JOIN stream s ON x.stream_id=s.id WHERE s.run_id=%lld",
             (long long)run);
    return db_scalar(db, sql);
}

/* Every way of asking agrees with the table. */
static void agree(gn_store *s, int64_t run, const char *when)
{
    long long want = true_count(run);
    int64_t n = -1;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_store_run_count(s, run, NULL, &n, &e) == 0);
    CHECK_MSG(n == want && listed_run(s, run) == want && listed_streams(s, run) == want,
              "%s: count %lld, listed %lld, streams %lld, table %lld", when, (long long)n,
              (long long)listed_run(s, run), (long long)listed_streams(s, run), want);
}

static void put(gn_writer *w, int64_t stream, int n)
{
    gn_err e;
    gn_err_clear(&e);
    gn_sample x;
    gn_sample_init(&x);
    x.stream = stream;
    for (int k = 0; k < n; k++) {
        x.t = k;
        CHECK(gn_writer_put(w, &x, NULL, &e) == 0);
    }
}

int main(void)
{
    if (!mkdtemp(dir))
        return 1;
    snprintf(db, sizeof db, "%s/s.db", dir);
    gn_err e;
    gn_err_clear(&e);
    gn_store *s = NULL;
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    int64_t run = 0, run2 = 0, p1 = 0, p2 = 0, dk = 0;
    gn_run_new rn = {.origin = "goniod", .sample_name = "c", .state = "running"};
    gn_stream_new sn = {.kind = "primary", .quantity = "raw", .channels = 1, .hemisphere = 'r'};
    CHECK(gn_store_begin(s, &e) == 0);
    CHECK(gn_store_run_create(s, &rn, &run, &e) == 0);
    sn.run = run;
    CHECK(gn_store_stream_create(s, &sn, &p1, &e) == 0);
    CHECK(gn_store_stream_create(s, &sn, &p2, &e) == 0);
    sn.kind = "dark";
    CHECK(gn_store_stream_create(s, &sn, &dk, &e) == 0);
    CHECK(gn_store_run_create(s, &rn, &run2, &e) == 0);
    CHECK(gn_store_commit(s, &e) == 0);
    agree(s, run, "empty");

    gn_writer *w = NULL;
    CHECK(gn_writer_open(&w, s, 0, &e) == 0);
    put(w, p1, 300), put(w, dk, 20), put(w, p2, 150), put(w, p1, 30);
    CHECK(gn_writer_commit(w, &e) == 0);
    agree(s, run, "after inserts");
    int64_t n = 0;
    CHECK(gn_store_run_count(s, run, "primary", &n, &e) == 0 && n == 480);
    CHECK(gn_store_run_count(s, run, "dark", &n, &e) == 0 && n == 20);
    CHECK(gn_store_run_count(s, run2, NULL, &n, &e) == 0 && n == 0);

    /* A batch thrown away takes its counts with it. */
    put(w, p2, 77);
    gn_writer_rollback(w);
    agree(s, run, "after rollback");

    /* The daemon's discard of an interrupted step (raw SQL on the writer's connection). */
    put(w, p2, 40);
    CHECK(gn_writer_commit(w, &e) == 0);
    CHECK(sqlite3_exec(gn_store_db(s),
                       "DELETE FROM sample WHERE stream_id IN (SELECT id FROM stream WHERE "
                       "run_id=1) AND id > 480",
                       NULL, NULL, NULL) == SQLITE_OK);
    agree(s, run, "after a discard");
    CHECK(gn_store_run_count(s, run, NULL, &n, &e) == 0 && n == 480);

    /* A reader on its own connection sees the same. */
    gn_store *r = NULL;
    CHECK(gn_store_open(&r, db, GN_STORE_RDONLY, &e) == 0);
    CHECK(listed_run(r, run) == 480 && listed_streams(r, run) == 480);
    gn_store_close(r);

    /* The end of the run: the index, and a recount that repairs rows written past the
     * writer (raw SQL); twice is the same as once. */
    char sql[160];
    snprintf(sql, sizeof sql, "INSERT INTO sample(stream_id,theta,phi,v0) VALUES(%lld,0,0,0)",
             (long long)p2);
    CHECK(sqlite3_exec(gn_store_db(s), sql, NULL, NULL, NULL) == SQLITE_OK);
    CHECK(gn_store_run_count(s, run, NULL, &n, &e) == 0 && n == 480);
    CHECK(gn_store_run_finish(s, run, &e) == 0);
    agree(s, run, "after finish");
    CHECK(gn_store_run_finish(s, run, &e) == 0);
    agree(s, run, "after a second finish");
    CHECK(db_scalar(db, "SELECT count(*) FROM sqlite_master WHERE type='index' AND "
                        "name='sample_stream'") == 1);
    put(w, p1, 5); /* inserts after it keep counting */
    CHECK(gn_writer_close(w, &e) == 0);
    agree(s, run, "after later inserts");

    /* Deleting a run removes its counts. */
    CHECK(gn_store_run_delete(s, run, &e) == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM stream_count") == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample") == 0);

    /* A version-1 session (no counts) with samples is migrated and counted. */
    CHECK(gn_store_begin(s, &e) == 0);
    CHECK(gn_store_run_create(s, &rn, &run, &e) == 0);
    sn.run = run, sn.kind = "primary";
    CHECK(gn_store_stream_create(s, &sn, &p1, &e) == 0);
    CHECK(gn_store_stream_create(s, &sn, &p2, &e) == 0);
    CHECK(gn_store_commit(s, &e) == 0);
    CHECK(gn_writer_open(&w, s, 0, &e) == 0);
    put(w, p1, 123);
    CHECK(gn_writer_close(w, &e) == 0);
    CHECK(sqlite3_exec(gn_store_db(s),
                       "DROP TRIGGER stream_count_new;"
                       "DROP TRIGGER sample_count_del; DROP TRIGGER sample_count_move;"
                       "DROP TABLE stream_count; ALTER TABLE sample DROP COLUMN sigma;"
                       /* the transcript back in its version-1 shape (migration 3 → 4) */
                       "DROP TABLE transcript; CREATE TABLE transcript(id INTEGER PRIMARY KEY,"
                       " run_id INTEGER, device TEXT NOT NULL, op TEXT NOT NULL,"
                       " t_request REAL NOT NULL, t_response REAL, request BLOB,"
                       " response BLOB, status INTEGER NOT NULL DEFAULT 0) STRICT;"
                       "CREATE INDEX transcript_run ON transcript(run_id, id);"
                       "PRAGMA user_version=1;",
                       NULL, NULL, NULL) == SQLITE_OK);
    gn_store_close(s);
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    CHECK(db_scalar(db, "PRAGMA user_version") == GN_STORE_SCHEMA_VERSION);
    agree(s, run, "after migration");
    CHECK(db_scalar(db, "SELECT count(*) FROM stream_count") == 2); /* the empty one too */
    CHECK(gn_store_check(s, &e) == 0);
    gn_store_close(s);

    char side[160];
    unlink(db);
    snprintf(side, sizeof side, "%s-wal", db), unlink(side);
    snprintf(side, sizeof side, "%s-shm", db), unlink(side);
    rmdir(dir);
    return check_done("test_store_count");
}
