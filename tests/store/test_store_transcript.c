/* test_store_transcript.c — the device transcript (store/transcript.c, migration 3 → 4):
 * records written with gn_store_transcript_add read back equal, field by field and in
 * order, with _each (texts with quotes and UTF-8, an error record, a bit-exact time); a
 * run without a transcript has 0 records; a call is all-or-nothing (a record with a
 * missing field adds none); inside the writer's transaction the records go with it (a
 * rollback drops them); deleting the run deletes its transcript; a version-3 database
 * with a row in the old transcript table migrates to 4 and keeps the row. */
#include "check.h"
#include "drivers.h"
#include "store.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[] = "/tmp/gn-test-transcript-XXXXXX";

typedef struct got {
    gn_xrec v[8];
    char text[8][4][128];
    int n;
    int stop_after; /* early stop: fn returns 7 after this many (0: never) */
} got;

static int collect(void *ctx, const gn_xrec *x)
{
    got *g = ctx;
    if (g->n < 8) {
        gn_xrec *d = &g->v[g->n];
        *d = *x;
        const char *src[4] = {x->device, x->op, x->request, x->response};
        for (int k = 0; k < 4; k++)
            snprintf(g->text[g->n][k], sizeof g->text[g->n][k], "%s", src[k] ? src[k] : "(null)");
        d->device = g->text[g->n][0];
        d->op = g->text[g->n][1];
        d->request = g->text[g->n][2];
        d->response = g->text[g->n][3];
    }
    g->n++;
    return g->stop_after && g->n >= g->stop_after ? 7 : 0;
}

static int same_rec(const gn_xrec *a, const gn_xrec *b)
{
    return memcmp(&a->t, &b->t, sizeof a->t) == 0 && strcmp(a->device, b->device) == 0 &&
           strcmp(a->op, b->op) == 0 && strcmp(a->request, b->request) == 0 &&
           strcmp(a->response, b->response) == 0 && a->rc == b->rc &&
           memcmp(&a->t_end, &b->t_end, sizeof a->t_end) == 0;
}

static int64_t count(gn_store *s, int64_t run)
{
    int64_t n = -1;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_store_transcript_count(s, run, &n, &e) == 0);
    return n;
}

static int64_t new_run(gn_store *s)
{
    gn_run_new r = {"sim", "sample", NULL, NULL, NULL, "idle"};
    int64_t id = 0;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_store_run_create(s, &r, &id, &e) == 0);
    return id;
}

int main(void)
{
    if (!mkdtemp(dir))
        return 1;
    char db[128], old[128];
    snprintf(db, sizeof db, "%s/s.db", dir);
    snprintf(old, sizeof old, "%s/old.db", dir);
    gn_err e;
    gn_err_clear(&e);

    gn_store *s = NULL;
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    CHECK(GN_STORE_SCHEMA_VERSION == 4);
    int64_t r1 = new_run(s), r2 = new_run(s);

    const gn_xrec recs[3] = {
        {0.1 + 0.2, "det_axis1", "move_abs", "{\"target\":30.0}", "{}", 0, 0.5},
        {101.00000000000001, "det_axis1", "status", "{}",
         "{\"position\":30.0,\"velocity\":-0.0,\"flags\":2,\"done_at\":null}", 0,
         101.00000000000003},
        {150, "det", "read", "{}",
         "{\"error\":\"garbled reply \\\"\xc2\xb5"
         "A?\\\"\"}",
         GN_EFORMAT, 151.25},
    };
    CHECK_MSG(gn_store_transcript_add(s, r1, recs, 3, &e) == 0, "%s", e.msg);
    CHECK(!gn_store_in_txn(s));
    CHECK(count(s, r1) == 3 && count(s, r2) == 0);

    got g = {0};
    CHECK(gn_store_transcript_each(s, r1, collect, &g, &e) == 0);
    CHECK(g.n == 3);
    for (int k = 0; k < 3 && k < g.n; k++)
        CHECK_MSG(same_rec(&g.v[k], &recs[k]), "record %d: %.17g %s %s %s %s %d", k, g.v[k].t,
                  g.v[k].device, g.v[k].op, g.v[k].request, g.v[k].response, g.v[k].rc);

    /* a run with none: fn never called */
    memset(&g, 0, sizeof g);
    CHECK(gn_store_transcript_each(s, r2, collect, &g, &e) == 0 && g.n == 0);
    CHECK(gn_store_transcript_each(s, 999, collect, &g, &e) == 0 && g.n == 0);

    /* early stop returns fn's value */
    memset(&g, 0, sizeof g);
    g.stop_after = 2;
    CHECK(gn_store_transcript_each(s, r1, collect, &g, &e) == 7 && g.n == 2);

    /* all or nothing: the second record lacks its op */
    gn_xrec bad[2] = {recs[0], recs[1]};
    bad[1].op = NULL;
    CHECK(gn_store_transcript_add(s, r2, bad, 2, &e) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "record 1"), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(count(s, r2) == 0 && !gn_store_in_txn(s));

    /* inside the writer's batch: it commits or rolls back with it */
    gn_writer *w = NULL;
    CHECK(gn_writer_open(&w, s, 0, &e) == 0);
    gn_stream_new sn = {r2, "primary", 0, 0, 'r', "raw", NULL, 1, 0, 0, NULL, NULL};
    int64_t stream = 0;
    CHECK(gn_store_stream_create(s, &sn, &stream, &e) == 0);
    gn_sample smp;
    gn_sample_init(&smp);
    smp.stream = stream;
    smp.theta = 10;
    smp.phi = 20;
    smp.v[0] = 1;
    CHECK(gn_writer_put(w, &smp, NULL, &e) == 0);
    CHECK(gn_store_in_txn(s));
    CHECK(gn_store_transcript_add(s, r2, recs, 2, &e) == 0);
    CHECK(gn_store_in_txn(s)); /* the writer's transaction stays open */
    CHECK(gn_store_transcript_add(s, r2, bad, 2, &e) == GN_EINVAL); /* its savepoint only */
    gn_err_clear(&e);
    CHECK(gn_store_in_txn(s) && count(s, r2) == 2);
    gn_writer_rollback(w);
    CHECK(count(s, r2) == 0);
    CHECK(gn_writer_put(w, &smp, NULL, &e) == 0);
    CHECK(gn_store_transcript_add(s, r2, recs + 1, 2, &e) == 0);
    CHECK(gn_writer_commit(w, &e) == 0);
    CHECK(gn_writer_close(w, &e) == 0);
    CHECK(count(s, r2) == 2);
    memset(&g, 0, sizeof g);
    CHECK(gn_store_transcript_each(s, r2, collect, &g, &e) == 0 && g.n == 2);
    CHECK(g.n == 2 && same_rec(&g.v[0], &recs[1]) && same_rec(&g.v[1], &recs[2]));
    int64_t ns = -1;
    CHECK(gn_store_run_count(s, r2, NULL, &ns, &e) == 0 && ns == 1);

    /* n == 0 is a no-op */
    CHECK(gn_store_transcript_add(s, r2, NULL, 0, &e) == 0 && count(s, r2) == 2);

    /* the run's deletion takes its transcript */
    CHECK(gn_store_run_delete(s, r1, &e) == 0);
    CHECK(count(s, r1) == 0 && count(s, r2) == 2);
    CHECK(gn_store_check(s, &e) == 0);
    gn_store_close(s);

    /* a version-3 database: the old transcript shape with one row, migrated to 4 */
    s = NULL;
    CHECK(gn_store_open(&s, old, GN_STORE_RW, &e) == 0);
    int64_t r3 = new_run(s);
    gn_store_close(s);
    sqlite3 *raw;
    CHECK(sqlite3_open(old, &raw) == SQLITE_OK);
    char sql[1024];
    snprintf(sql, sizeof sql,
             "DROP TABLE transcript;"
             "CREATE TABLE transcript(id INTEGER PRIMARY KEY, run_id INTEGER REFERENCES run(id) "
             "ON DELETE CASCADE, device TEXT NOT NULL, op TEXT NOT NULL, t_request REAL NOT NULL,"
             " t_response REAL, request BLOB, response BLOB, status INTEGER NOT NULL DEFAULT 0)"
             " STRICT;"
             "CREATE INDEX transcript_run ON transcript(run_id, id);"
             "INSERT INTO transcript VALUES(5, %lld, 'lamp', 'set_on', 2.5, 2.75, "
             "CAST('{\"on\":1}' AS BLOB), NULL, -3);"
             "PRAGMA user_version=3;",
             (long long)r3);
    char *msg = NULL;
    CHECK_MSG(sqlite3_exec(raw, sql, NULL, NULL, &msg) == SQLITE_OK, "%s", msg ? msg : "");
    sqlite3_free(msg);
    sqlite3_close(raw);
    s = NULL;
    CHECK_MSG(gn_store_open(&s, old, GN_STORE_RW, &e) == 0, "%s", e.msg);
    if (s) {
        sqlite3_stmt *st;
        CHECK(sqlite3_prepare_v2(gn_store_db(s), "PRAGMA user_version", -1, &st, NULL) == 0);
        CHECK(sqlite3_step(st) == SQLITE_ROW && sqlite3_column_int(st, 0) == 4);
        sqlite3_finalize(st);
        memset(&g, 0, sizeof g);
        CHECK(gn_store_transcript_each(s, r3, collect, &g, &e) == 0 && g.n == 1);
        gn_xrec want = {2.5, "lamp", "set_on", "{\"on\":1}", "{}", -3, 2.75}; /* t_response */
        CHECK(g.n == 1 && same_rec(&g.v[0], &want));
        CHECK(sqlite3_prepare_v2(gn_store_db(s), "SELECT seq FROM transcript", -1, &st, NULL) == 0);
        CHECK(sqlite3_step(st) == SQLITE_ROW && sqlite3_column_int(st, 0) == 5);
        sqlite3_finalize(st);
        CHECK(gn_store_transcript_add(s, r3, recs, 1, &e) == 0 && count(s, r3) == 2);
        CHECK(gn_store_check(s, &e) == 0);
        gn_store_close(s);
    }

    char cmd[160];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(system(cmd) == 0);
    return check_done("test_store_transcript");
}
