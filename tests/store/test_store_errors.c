/* test_store_errors.c — the store's refusals and edge paths, each with its message naming
 * the database: a read-only connection refuses every write; read-only opens of an empty
 * file (schema 0) and of an older schema are refused with the version; a migration that
 * fails leaves the database at its old version; a second writer, a nested transaction and
 * a sample of a stream that does not exist are refused (and the refused sample is not
 * counted); run_finish inside the writer's transaction counts each sample once; early
 * stops of the listing callbacks; run/meta lookups of a missing run; text columns cut at a
 * UTF-8 boundary; a damaged page reported by the integrity check. Expected counts are the
 * rows this test wrote. */
#include "check.h"
#include "store.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[] = "/tmp/gn-test-storeerr-XXXXXX";

static int exec_raw(const char *path, const char *sql)
{
    sqlite3 *d;
    int rc = sqlite3_open(path, &d);
    if (rc == SQLITE_OK)
        rc = sqlite3_exec(d, sql, NULL, NULL, NULL);
    sqlite3_close(d);
    return rc;
}

static long long scalar(gn_store *s, const char *sql)
{
    sqlite3_stmt *st;
    long long v = -1;
    if (sqlite3_prepare_v2(gn_store_db(s), sql, -1, &st, NULL) == SQLITE_OK) {
        if (sqlite3_step(st) == SQLITE_ROW)
            v = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
    }
    return v;
}

static int stop_after_first(void *ctx, const gn_run_info *ri)
{
    int *n = ctx;
    (*n)++;
    (void)ri;
    return 42;
}

static int stop_stream(void *ctx, const gn_stream_info *si)
{
    int *n = ctx;
    (*n)++;
    (void)si;
    return 43;
}

static int stop_sample(void *ctx, const gn_sample *x)
{
    int *n = ctx;
    (*n)++;
    (void)x;
    return 44;
}

static int stop_sample_never(void *ctx, const gn_sample *x)
{
    (*(int *)ctx)++;
    (void)x;
    return 0;
}

static int keep_name(void *ctx, const gn_run_info *ri)
{
    memcpy(ctx, ri, sizeof *ri);
    return 0;
}

/* msg is "<path>: <rest...>" with rest starting as given. */
static int msg_is(const gn_err *e, const char *path, const char *rest)
{
    size_t n = strlen(path);
    return strncmp(e->msg, path, n) == 0 && strncmp(e->msg + n, ": ", 2) == 0 &&
           strncmp(e->msg + n + 2, rest, strlen(rest)) == 0;
}

int main(void)
{
    if (!mkdtemp(dir))
        return 1;
    char db[128];
    snprintf(db, sizeof db, "%s/s.db", dir);
    gn_err e;
    gn_err_clear(&e);

    /* A session with one run of two streams. */
    gn_store *s = NULL;
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    int64_t run = 0, st1 = 0, st2 = 0;
    gn_run_new rn = {.origin = "import", .sample_name = "r1"}; /* no state: idle */
    CHECK(gn_store_run_create(s, &rn, &run, &e) == 0);
    gn_stream_new sn = {.run = run, .kind = "primary", .quantity = "BSDF", .normalised = 1};
    CHECK(gn_store_stream_create(s, &sn, &st1, &e) == 0);
    sn.kind = "dark";
    sn.quantity = "raw";
    sn.channels = 3;
    CHECK(gn_store_stream_create(s, &sn, &st2, &e) == 0);
    gn_run_info ri;
    CHECK(gn_store_run_get(s, run, &ri, &e) == 0);
    CHECK(strcmp(ri.state, "idle") == 0 && ri.streams == 2 && ri.samples == 0);
    CHECK(strcmp(ri.origin, "import") == 0);

    /* A nested transaction is refused; commit/rollback without one do nothing. */
    CHECK(gn_store_commit(s, &e) == 0);
    gn_store_rollback(s);
    CHECK(gn_store_begin(s, &e) == 0);
    CHECK(gn_store_in_txn(s) == 1);
    CHECK(gn_store_begin(s, &e) == GN_ESTATE);
    CHECK_MSG(msg_is(&e, db, "transaction already open"), "%s", e.msg);
    gn_err_clear(&e);
    gn_store_rollback(s);
    CHECK(gn_store_in_txn(s) == 0);

    /* A second writer on the same store is refused. */
    gn_writer *w = NULL, *w2 = NULL;
    CHECK(gn_writer_open(&w, s, 0, &e) == 0);
    CHECK(gn_writer_open(&w2, s, 0, &e) == GN_ESTATE && w2 == NULL);
    CHECK_MSG(msg_is(&e, db, "a sample writer is already open"), "%s", e.msg);
    gn_err_clear(&e);

    /* A sample of a stream that does not exist: refused (foreign key) and not counted;
     * the good samples around it are counted exactly. */
    gn_sample x;
    gn_sample_init(&x);
    x.stream = st1;
    x.gain = 2;
    x.integ = 0.001;
    x.monitor = 1.5;
    x.v[1] = 1, x.v[2] = 2;
    for (int k = 0; k < 3; k++)
        CHECK(gn_writer_put(w, &x, NULL, &e) == 0);
    x.stream = 9999;
    CHECK(gn_writer_put(w, &x, NULL, &e) == GN_EDB);
    CHECK_MSG(msg_is(&e, db, "insert sample (stream 9999): "), "%s", e.msg);
    gn_err_clear(&e);
    /* Streams alternate: the per-stream counts follow. */
    for (int k = 0; k < 4; k++) {
        x.stream = k % 2 ? st1 : st2;
        CHECK(gn_writer_put(w, &x, NULL, &e) == 0);
    }
    /* run_finish inside the writer's open transaction: the index, then the counts. */
    CHECK(gn_store_run_finish(s, run, &e) == 0);
    CHECK(gn_writer_commit(w, &e) == 0);
    CHECK(scalar(s, "SELECT n FROM stream_count WHERE stream_id=1") == 5);
    CHECK(scalar(s, "SELECT n FROM stream_count WHERE stream_id=2") == 2);
    int64_t n = -1;
    CHECK(gn_store_run_count(s, run, NULL, &n, &e) == 0 && n == 7);
    CHECK(gn_store_run_count(s, run, "dark", &n, &e) == 0 && n == 2);
    CHECK(gn_store_run_count(s, run, "beam", &n, &e) == 0 && n == 0);
    CHECK(gn_store_run_count(s, run + 1, NULL, &n, &e) == 0 && n == 0);
    CHECK(scalar(s, "SELECT count(*) FROM sqlite_master WHERE name='sample_stream'") == 1);
    /* The pending rows of a rolled-back batch are forgotten with their counts. */
    x.stream = st1;
    CHECK(gn_writer_put(w, &x, NULL, &e) == 0);
    gn_store_rollback(s);
    CHECK(gn_writer_close(w, &e) == 0);
    CHECK(gn_store_run_count(s, run, "primary", &n, &e) == 0 && n == 5);

    /* Early stops return the callback's value after one row. */
    int calls = 0;
    gn_run_new rn2 = {.origin = "sim", .sample_name = "r2", .state = "done"};
    int64_t run2 = 0;
    CHECK(gn_store_run_create(s, &rn2, &run2, &e) == 0);
    CHECK(gn_store_runs(s, stop_after_first, &calls, &e) == 42 && calls == 1);
    calls = 0;
    CHECK(gn_store_streams(s, run, stop_stream, &calls, &e) == 43 && calls == 1);
    calls = 0;
    CHECK(gn_store_samples(s, st1, stop_sample, &calls, &e) == 44 && calls == 1);
    calls = 0;
    CHECK(gn_store_samples(s, 12345, stop_sample, &calls, &e) == 0 && calls == 0);

    /* Missing runs. */
    char want[256];
    snprintf(want, sizeof want, "%s: no run 777", db);
    CHECK(gn_store_run_meta_set(s, 777, "{}", &e) == GN_ENOTFOUND);
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    gn_err_clear(&e);
    char *meta = (char *)"x";
    CHECK(gn_store_run_meta(s, run, &meta, &e) == 0 && meta == NULL); /* none stored */
    CHECK(gn_store_run_meta_set(s, run, NULL, &e) == 0);

    /* A sample name longer than the listing's 127 bytes is cut before a UTF-8 sequence:
     * 126 ASCII bytes then "é" (2 bytes) would end at byte 128, so it is cut to 126. */
    char name[200];
    memset(name, 'a', 126);
    strcpy(name + 126, "\xc3\xa9tail");
    gn_run_new rn3 = {.origin = "sim", .sample_name = name};
    int64_t run3 = 0;
    CHECK(gn_store_run_create(s, &rn3, &run3, &e) == 0);
    CHECK(gn_store_run_get(s, run3, &ri, &e) == 0);
    CHECK_MSG(strlen(ri.sample_name) == 126 && strspn(ri.sample_name, "a") == 126, "%zu",
              strlen(ri.sample_name));
    CHECK(gn_store_run_meta_set(s, run3, "{\"k\":1}", &e) == 0);
    gn_store_close(s);

    /* Read-only: every write is refused with sqlite's reason, the reads still work. */
    CHECK(gn_store_open(&s, db, GN_STORE_RDONLY, &e) == 0);
    int64_t id = 0;
    CHECK(gn_store_run_create(s, &rn, &id, &e) == GN_EDB);
    CHECK_MSG(msg_is(&e, db, "insert run: ") && strstr(e.msg, "readonly"), "%s", e.msg);
    gn_err_clear(&e);
    sn.run = run;
    CHECK(gn_store_stream_create(s, &sn, &id, &e) == GN_EDB);
    CHECK_MSG(msg_is(&e, db, "insert stream: ") && strstr(e.msg, "readonly"), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_store_run_delete(s, run, &e) == GN_EDB);
    CHECK_MSG(msg_is(&e, db, "delete run: "), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_store_stream_delete(s, st1, &e) == GN_EDB);
    CHECK_MSG(msg_is(&e, db, "delete stream: "), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_store_run_meta_set(s, run, "{}", &e) == GN_EDB);
    CHECK_MSG(msg_is(&e, db, "update run meta: "), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_store_run_finish(s, run, &e) == GN_EDB); /* the recount writes */
    CHECK_MSG(msg_is(&e, db, "recount samples: ") && strstr(e.msg, "readonly"), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_store_run_count(s, run, NULL, &n, &e) == 0 && n == 7);
    /* A writer on a read-only store: the insert is refused with sqlite's reason, and
     * closing cannot commit what it opened (GN_EDB), then leaves no transaction open. */
    CHECK(gn_writer_open(&w, s, 0, &e) == 0);
    x.stream = st1;
    CHECK(gn_writer_put(w, &x, NULL, &e) == GN_EDB);
    CHECK_MSG(msg_is(&e, db, "insert sample (stream 1): ") && strstr(e.msg, "readonly"), "%s",
              e.msg);
    gn_err_clear(&e);
    CHECK(gn_writer_close(w, &e) == GN_EDB);
    CHECK_MSG(strstr(e.msg, "readonly") != NULL, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_store_in_txn(s) == 0);
    CHECK(gn_store_check(s, &e) == 0);
    CHECK(gn_store_run_meta(s, run3, &meta, &e) == 0 && meta && strcmp(meta, "{\"k\":1}") == 0);
    free(meta);
    gn_run_info last;
    CHECK(gn_store_runs(s, keep_name, &last, &e) == 0 && last.id == run3);
    gn_store_close(s);
    gn_store_close(NULL);

    /* run_finish with the writer open but no transaction: the counts stay exact. */
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    CHECK(gn_writer_open(&w, s, 0, &e) == 0);
    x.stream = st1;
    CHECK(gn_writer_put(w, &x, NULL, &e) == 0);
    CHECK(gn_writer_commit(w, &e) == 0);
    CHECK(gn_store_run_finish(s, run, &e) == 0);
    CHECK(gn_store_run_count(s, run, "primary", &n, &e) == 0 && n == 6);
    CHECK(gn_writer_close(w, &e) == 0);
    CHECK(gn_store_run_count(s, run, "primary", &n, &e) == 0 && n == 6);
    /* 2000 more runs make a few pages of data for the damage below. */
    for (int k = 0; k < 2000; k++) { /* one CHECK each: 2000 checks */
        char nm[64];
        snprintf(nm, sizeof nm, "filler run %d with a longish name to fill pages", k);
        gn_run_new rf = {.origin = "sim", .sample_name = nm};
        int64_t idf;
        if (k == 0)
            CHECK(gn_store_begin(s, &e) == 0);
        CHECK(gn_store_run_create(s, &rf, &idf, &e) == 0);
    }
    CHECK(gn_store_commit(s, &e) == 0);
    gn_store_close(s);

    /* A damaged page: integrity_check names it (or sqlite refuses the read), with the
     * database's path. */
    char dam[128];
    snprintf(dam, sizeof dam, "%s/damaged.db", dir);
    sqlite3 *ck;
    CHECK(sqlite3_open(db, &ck) == SQLITE_OK); /* everything in the main file, no WAL */
    CHECK(sqlite3_exec(ck, "PRAGMA wal_checkpoint(TRUNCATE)", NULL, NULL, NULL) == SQLITE_OK);
    sqlite3_close(ck);
    char cpcmd[300];
    snprintf(cpcmd, sizeof cpcmd, "cp %s %s", db, dam);
    CHECK(system(cpcmd) == 0);
    FILE *df = fopen(dam, "r+b");
    CHECK(df != NULL);
    if (df) {
        fseek(df, 0, SEEK_END);
        long size = ftell(df);
        CHECK(size > 16 * 4096);
        unsigned char junk[4096];
        memset(junk, 0x5a, sizeof junk);
        /* the second half of the file: most of the 2000 runs just written */
        for (long pg = size / 4096 / 2; pg < size / 4096; pg++) {
            fseek(df, pg * 4096, SEEK_SET);
            CHECK(fwrite(junk, 1, sizeof junk, df) == sizeof junk);
        }
        fclose(df);
    }
    CHECK(gn_store_open(&s, dam, GN_STORE_RDONLY, &e) == 0);
    if (s) {
        CHECK(gn_store_check(s, &e) == GN_EDB);
        CHECK_MSG(msg_is(&e, dam, "integrity_check: "), "%s", e.msg);
        gn_err_clear(&e);
        /* Listing every run reads the damaged page: refused, not cut short silently. */
        CHECK(gn_store_runs(s, keep_name, &last, &e) == GN_EDB);
        CHECK_MSG(msg_is(&e, dam, "list runs: "), "%s", e.msg);
        gn_err_clear(&e);
        /* So do the lookups of the runs whose rows it held, and only with that message. */
        int bad_get = 0, bad_meta = 0, odd = 0;
        for (int64_t id = 1; id <= 2003; id++) {
            gn_err le;
            gn_err_clear(&le);
            int r = gn_store_run_get(s, id, &ri, &le);
            if (r == GN_EDB && msg_is(&le, dam, "get run: "))
                bad_get++;
            else if (r != 0)
                odd++;
            gn_err_clear(&le);
            char *mt = NULL;
            r = gn_store_run_meta(s, id, &mt, &le);
            free(mt);
            if (r == GN_EDB && msg_is(&le, dam, "read run meta: "))
                bad_meta++;
            else if (r != 0)
                odd++;
        }
        CHECK_MSG(bad_get > 0 && bad_meta > 0 && odd == 0, "%d %d %d", bad_get, bad_meta, odd);
        gn_store_close(s);
    }

    /* A stream whose sample pages are damaged: reading it is refused, not cut short. */
    char dam2[128];
    snprintf(dam2, sizeof dam2, "%s/damaged2.db", dir);
    CHECK(gn_store_open(&s, dam2, GN_STORE_RW, &e) == 0);
    int64_t r2 = 0, s2 = 0;
    CHECK(gn_store_run_create(s, &rn, &r2, &e) == 0);
    sn.run = r2;
    CHECK(gn_store_stream_create(s, &sn, &s2, &e) == 0);
    CHECK(gn_writer_open(&w, s, 0, &e) == 0);
    x.stream = s2;
    int put_failed = 0;
    for (int k = 0; k < 20000; k++)
        put_failed += gn_writer_put(w, &x, NULL, &e) != 0;
    CHECK(put_failed == 0);
    CHECK(gn_writer_close(w, &e) == 0);
    gn_store_close(s);
    CHECK(sqlite3_open(dam2, &ck) == SQLITE_OK);
    CHECK(sqlite3_exec(ck, "PRAGMA wal_checkpoint(TRUNCATE)", NULL, NULL, NULL) == SQLITE_OK);
    sqlite3_close(ck);
    df = fopen(dam2, "r+b");
    CHECK(df != NULL);
    if (df) {
        fseek(df, 0, SEEK_END);
        long size = ftell(df);
        unsigned char junk[4096];
        memset(junk, 0xa5, sizeof junk);
        for (long pg = size / 4096 / 2; pg < size / 4096; pg++) {
            fseek(df, pg * 4096, SEEK_SET);
            CHECK(fwrite(junk, 1, sizeof junk, df) == sizeof junk);
        }
        fclose(df);
    }
    CHECK(gn_store_open(&s, dam2, GN_STORE_RDONLY, &e) == 0);
    if (s) {
        calls = 0;
        CHECK(gn_store_samples(s, s2, stop_sample_never, &calls, &e) == GN_EDB);
        CHECK_MSG(msg_is(&e, dam2, "read samples: "), "%s", e.msg);
        CHECK(calls < 20000); /* some were read before the damage */
        gn_err_clear(&e);
        gn_store_close(s);
    }
    /* A read-write open of something that is not a database: the first PRAGMA says so. */
    char junk2[128];
    snprintf(junk2, sizeof junk2, "%s/junk.txt", dir);
    df = fopen(junk2, "w");
    if (df) {
        for (int k = 0; k < 200; k++)
            fputs("this is a text file, not an SQLite database\n", df);
        fclose(df);
    }
    CHECK(gn_store_open(&s, junk2, GN_STORE_RW, &e) == GN_EDB && s == NULL);
    CHECK_MSG(msg_is(&e, junk2, "PRAGMA journal_mode=WAL: ") && strstr(e.msg, "not a database"),
              "%s", e.msg);
    gn_err_clear(&e);

    /* The read-only open refuses an empty database and an older schema, by version. */
    char empty[128], old[128], bad[128];
    snprintf(empty, sizeof empty, "%s/empty.db", dir);
    CHECK(exec_raw(empty, "CREATE TABLE t(a)") == SQLITE_OK);
    CHECK(gn_store_open(&s, empty, GN_STORE_RDONLY, &e) == GN_EDB && s == NULL);
    snprintf(want, sizeof want, "%s: not a gonio session database (schema version 0)", empty);
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    gn_err_clear(&e);
    snprintf(old, sizeof old, "%s/old.db", dir);
    CHECK(exec_raw(old, "PRAGMA user_version=2") == SQLITE_OK);
    CHECK(gn_store_open(&s, old, GN_STORE_RDONLY, &e) == GN_EDB);
    snprintf(want, sizeof want, "%s: schema version 2, this gonio reads %d", old,
             GN_STORE_SCHEMA_VERSION);
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    gn_err_clear(&e);
    snprintf(want, sizeof want, "%s/none.db", dir);
    CHECK(gn_store_open(&s, want, GN_STORE_RDONLY, &e) == GN_EDB);
    CHECK_MSG(msg_is(&e, want, "cannot open database: "), "%s", e.msg);
    gn_err_clear(&e);

    /* A migration that fails (1 → 2 meets a table of its name) rolls back: the database
     * stays at version 1 with its rows. */
    snprintf(bad, sizeof bad, "%s/bad.db", dir);
    CHECK(exec_raw(bad, "CREATE TABLE stream_count(x); INSERT INTO stream_count VALUES(5);"
                        "PRAGMA user_version=1") == SQLITE_OK);
    CHECK(gn_store_open(&s, bad, GN_STORE_RW, &e) == GN_EDB && s == NULL);
    snprintf(want, sizeof want, "%s: migration 1\xe2\x86\x92" "2 failed: table stream_count "
             "already exists", bad);
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    gn_err_clear(&e);
    sqlite3 *raw;
    CHECK(sqlite3_open(bad, &raw) == SQLITE_OK);
    sqlite3_stmt *q;
    CHECK(sqlite3_prepare_v2(raw, "PRAGMA user_version", -1, &q, NULL) == SQLITE_OK);
    CHECK(sqlite3_step(q) == SQLITE_ROW && sqlite3_column_int(q, 0) == 1);
    sqlite3_finalize(q);
    CHECK(sqlite3_prepare_v2(raw, "SELECT x FROM stream_count", -1, &q, NULL) == SQLITE_OK);
    CHECK(sqlite3_step(q) == SQLITE_ROW && sqlite3_column_int(q, 0) == 5);
    sqlite3_finalize(q);
    sqlite3_close(raw);

    /* Closing with an open transaction rolls it back. */
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    CHECK(gn_store_begin(s, &e) == 0);
    CHECK(gn_store_run_delete(s, run, &e) == 0);
    gn_store_close(s);
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    CHECK(gn_store_run_get(s, run, &ri, &e) == 0 && ri.samples == 8); /* 6 primary, 2 dark */
    /* An explicit delete inside a transaction commits with it. */
    CHECK(gn_store_begin(s, &e) == 0);
    CHECK(gn_store_stream_delete(s, st2, &e) == 0);
    CHECK(gn_store_commit(s, &e) == 0);
    CHECK(gn_store_run_get(s, run, &ri, &e) == 0 && ri.samples == 6 && ri.streams == 1);
    gn_store_close(s);

    char cmd[160];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(system(cmd) == 0);
    return check_done("test_store_errors");
}
