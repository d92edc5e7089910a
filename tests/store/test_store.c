/* test_store.c — the session store: migration and version refusal, batched commits, reads
 * from a second read-only connection while the writer holds a transaction, NULL mapping
 * of absent fields, rollback, cascade delete, integrity. */
#include "check.h"
#include "store.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[64];

static void path_of(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/%s", dir, name);
}

static long long count_samples(const char *path)
{
    gn_store *r = NULL;
    gn_err e;
    gn_err_clear(&e);
    if (gn_store_open(&r, path, GN_STORE_RDONLY, &e))
        return -1;
    sqlite3_stmt *st;
    long long n = -1;
    if (sqlite3_prepare_v2(gn_store_db(r), "SELECT count(*) FROM sample", -1, &st, NULL) ==
        SQLITE_OK) {
        if (sqlite3_step(st) == SQLITE_ROW)
            n = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
    }
    gn_store_close(r);
    return n;
}

static int collect(void *ctx, const gn_sample *x)
{
    gn_sample *out = ctx;
    out[0] = *x;
    return 0;
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/gn-test-store-XXXXXX");
    if (!mkdtemp(dir))
        return 1;
    char db[128];
    path_of(db, sizeof db, "s.db");
    gn_err e;
    gn_err_clear(&e);

    /* Fresh database: migrated to the current version. */
    gn_store *s = NULL;
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    sqlite3_stmt *st;
    CHECK(sqlite3_prepare_v2(gn_store_db(s), "PRAGMA user_version", -1, &st, NULL) == SQLITE_OK);
    CHECK(sqlite3_step(st) == SQLITE_ROW);
    CHECK(sqlite3_column_int(st, 0) == GN_STORE_SCHEMA_VERSION);
    sqlite3_finalize(st);
    CHECK(sqlite3_prepare_v2(gn_store_db(s), "PRAGMA journal_mode", -1, &st, NULL) == SQLITE_OK);
    CHECK(sqlite3_step(st) == SQLITE_ROW);
    CHECK(strcmp((const char *)sqlite3_column_text(st, 0), "wal") == 0);
    sqlite3_finalize(st);

    int64_t run = 0, stream = 0;
    gn_run_new rn = {.origin = "sim", .sample_name = "t", .state = "running"};
    CHECK(gn_store_begin(s, &e) == 0);
    CHECK(gn_store_run_create(s, &rn, &run, &e) == 0);
    gn_stream_new sn = {.run = run, .kind = "primary", .theta_i = 30, .quantity = "BSDF",
                        .channels = 1, .hemisphere = 'r', .normalised = 1};
    CHECK(gn_store_stream_create(s, &sn, &stream, &e) == 0);
    CHECK(gn_store_commit(s, &e) == 0);

    /* Invalid rows are refused by the schema (CHECK constraints) with a message. */
    gn_stream_new bad = sn;
    bad.kind = "nonsense";
    int64_t bad_id = 0;
    CHECK(gn_store_stream_create(s, &bad, &bad_id, &e) == GN_EDB);
    CHECK(strstr(e.msg, "insert stream") != NULL);
    gn_err_clear(&e);

    /* One-transaction writer: a reader sees nothing until the commit. */
    gn_writer *w = NULL;
    CHECK(gn_writer_open(&w, s, 0, &e) == 0);
    gn_sample x;
    gn_sample_init(&x);
    x.stream = stream;
    int64_t seq = 0, first = 0;
    for (int k = 0; k < 1000; k++) {
        x.theta = k * 0.01;
        x.phi = k * 0.2;
        x.v[0] = 1.0 / (k + 1);
        CHECK(gn_writer_put(w, &x, &seq, &e) == 0);
        if (k == 0)
            first = seq;
    }
    CHECK(seq == first + 999);
    CHECK(count_samples(db) == 0);
    CHECK(gn_writer_commit(w, &e) == 0);
    CHECK(count_samples(db) == 1000);

    /* Rollback discards only the uncommitted batch. */
    for (int k = 0; k < 10; k++)
        CHECK(gn_writer_put(w, &x, NULL, &e) == 0);
    gn_writer_rollback(w);
    CHECK(count_samples(db) == 1000);
    CHECK(gn_writer_close(w, &e) == 0);

    /* Interval writer: a tiny interval commits on every put. */
    CHECK(gn_writer_open(&w, s, 1e-12, &e) == 0);
    for (int k = 0; k < 5; k++)
        CHECK(gn_writer_put(w, &x, NULL, &e) == 0);
    gn_writer_stats ws;
    gn_writer_stats_get(w, &ws);
    CHECK(ws.rows == 5 && ws.commits == 5);
    CHECK(count_samples(db) == 1005);

    /* Absent optional fields round-trip as NAN / -1; present ones exactly. */
    gn_sample y;
    gn_sample_init(&y);
    y.stream = stream;
    y.theta = 12.345678901234567;
    y.phi = 359.9;
    y.v[0] = -1.25e-5;
    y.ax[2] = 7.5;
    y.gain = 4;
    y.flags = GN_SAMPLE_AFTER_RESUME;
    CHECK(gn_writer_put(w, &y, &seq, &e) == 0);
    CHECK(gn_writer_close(w, &e) == 0);
    CHECK(gn_store_index(s, &e) == 0);
    CHECK(gn_store_index(s, &e) == 0); /* idempotent */
    gn_sample got[1];
    sqlite3_stmt *q;
    CHECK(sqlite3_prepare_v2(gn_store_db(s), "SELECT max(id) FROM sample", -1, &q, NULL) == 0);
    CHECK(sqlite3_step(q) == SQLITE_ROW && sqlite3_column_int64(q, 0) == seq);
    sqlite3_finalize(q);
    CHECK(gn_store_samples(s, stream, collect, got, &e) == 0); /* last one wins in collect */
    CHECK(got[0].theta == y.theta && got[0].phi == y.phi && got[0].v[0] == y.v[0]);
    CHECK(isnan(got[0].t) && isnan(got[0].v[1]) && isnan(got[0].ax[0]) && got[0].ax[2] == 7.5);
    CHECK(got[0].gain == 4 && isnan(got[0].integ) && got[0].flags == GN_SAMPLE_AFTER_RESUME);
    CHECK(isnan(got[0].sigma)); /* absent uncertainty is NULL */

    /* sigma (migration of issue 9) round-trips exactly; meta get/set; stream delete. */
    int64_t st2 = 0;
    CHECK(gn_store_stream_create(s, &sn, &st2, &e) == 0);
    CHECK(gn_writer_open(&w, s, 0, &e) == 0);
    y.stream = st2;
    y.sigma = 3.0e-7;
    CHECK(gn_writer_put(w, &y, NULL, &e) == 0);
    CHECK(gn_writer_close(w, &e) == 0);
    CHECK(gn_store_samples(s, st2, collect, got, &e) == 0);
    CHECK(got[0].sigma == 3.0e-7);
    char *meta = NULL;
    CHECK(gn_store_run_meta_set(s, run, "{\"a\":1}", &e) == 0);
    CHECK(gn_store_run_meta(s, run, &meta, &e) == 0 && meta && strcmp(meta, "{\"a\":1}") == 0);
    free(meta);
    CHECK(gn_store_run_meta(s, run + 100, &meta, &e) == GN_ENOTFOUND);
    gn_err_clear(&e);
    CHECK(gn_store_stream_delete(s, st2, &e) == 0);

    gn_run_info ri;
    CHECK(gn_store_run_get(s, run, &ri, &e) == 0);
    CHECK(ri.samples == 1006 && ri.streams == 1 && strcmp(ri.state, "running") == 0);
    CHECK(strlen(ri.uuid) == 36);
    CHECK(gn_store_run_get(s, run + 100, &ri, &e) == GN_ENOTFOUND);
    CHECK(strstr(e.msg, "no run") != NULL);
    gn_err_clear(&e);
    CHECK(gn_store_check(s, &e) == 0);

    /* Delete cascades to streams and samples. */
    CHECK(gn_store_run_delete(s, run, &e) == 0);
    CHECK(count_samples(db) == 0);
    gn_store_close(s);

    /* A database from a newer gonio is refused and left untouched. */
    char newer[128];
    path_of(newer, sizeof newer, "newer.db");
    sqlite3 *raw;
    CHECK(sqlite3_open(newer, &raw) == SQLITE_OK);
    CHECK(sqlite3_exec(raw, "PRAGMA user_version=99; CREATE TABLE x(a);", 0, 0, 0) == 0);
    sqlite3_close(raw);
    CHECK(gn_store_open(&s, newer, GN_STORE_RW, &e) == GN_EDB && s == NULL);
    CHECK(strstr(e.msg, "newer") != NULL && strstr(e.msg, newer) != NULL);
    gn_err_clear(&e);
    CHECK(sqlite3_open(newer, &raw) == SQLITE_OK);
    CHECK(sqlite3_prepare_v2(raw, "PRAGMA user_version", -1, &st, NULL) == 0);
    CHECK(sqlite3_step(st) == SQLITE_ROW && sqlite3_column_int(st, 0) == 99);
    sqlite3_finalize(st);
    sqlite3_close(raw);

    /* Read-only open of something that is not a gonio database. */
    char junk[128];
    path_of(junk, sizeof junk, "junk.db");
    FILE *f = fopen(junk, "w");
    fputs("this is not sqlite\n", f);
    fclose(f);
    CHECK(gn_store_open(&s, junk, GN_STORE_RDONLY, &e) == GN_EDB);
    CHECK(strstr(e.msg, junk) != NULL);
    gn_err_clear(&e);
    CHECK(gn_store_open(&s, "/nonexistent-dir/x.db", GN_STORE_RW, &e) == GN_EDB);
    CHECK(strstr(e.msg, "/nonexistent-dir/x.db") != NULL);

    char cmd[160];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(system(cmd) == 0);
    return check_done("test_store");
}
