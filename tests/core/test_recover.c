/* test_recover.c — start-up recovery (daemon/core.c recover()) on databases edited by
 * hand with sqlite3: an interrupted goniod run comes back paused(recovered) at its
 * checkpoint step, the samples past its checkpoint are discarded and the run clock goes
 * on after the last kept sample; a stored plan that does not parse (or is missing), a
 * resume hash that differs (or is missing) and a missing stream refuse the start with
 * messages naming the database and the run; a run of another origin is not recovered; a
 * second core on the same database and a database from a newer gonio are refused. */
#include "check.h"
#include "core_util.h"
#include "store.h"

#include <math.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-recover-XXXXXX";

static int open_core(gn_core **c, const char *db, gn_err *e)
{
    /* commit_interval 0: the default (0.5 s); a small writer queue of its own. */
    gn_core_cfg cfg = {.db_path = db, .clock_virtual = 1, .clock_speed = 0,
                       .commit_interval = 0, .suspend_retry_s = 10, .max_retries = 2,
                       .queue_cap = 4096};
    gn_err_clear(e);
    *c = NULL;
    return gn_core_open(c, &cfg, e);
}

static int sql(const char *db, const char *text)
{
    sqlite3 *d;
    int rc = sqlite3_open(db, &d);
    char *msg = NULL;
    if (rc == SQLITE_OK && (rc = sqlite3_exec(d, text, NULL, NULL, &msg)) != SQLITE_OK)
        fprintf(stderr, "%s: %s\n", text, msg);
    sqlite3_free(msg);
    sqlite3_close(d);
    return rc;
}

/* A copy of the template database src as name, edited by edit (may be NULL). */
static void variant(const char *src, char *out, size_t n, const char *name, const char *edit)
{
    snprintf(out, n, "%s/%s", tmp, name);
    char cmd[700];
    snprintf(cmd, sizeof cmd, "cp %s %s", src, out);
    CHECK(system(cmd) == 0);
    if (edit)
        CHECK(sql(out, edit) == SQLITE_OK);
}

/* Opening the core on db fails with GN_EDB and exactly "<db>: " rest. */
static void refused(const char *db, const char *rest)
{
    gn_core *c;
    gn_err e;
    int rc = open_core(&c, db, &e);
    char want[1200];
    snprintf(want, sizeof want, "%s: %s", db, rest);
    CHECK_MSG(rc == GN_EDB && c == NULL && strcmp(e.msg, want) == 0,
              "rc %d\n   got '%s'\n  want '%s'", rc, e.msg, want);
    gn_core_close(c);
}

static void text_of(const char *db, const char *q, char *out, size_t n)
{
    sqlite3 *d;
    sqlite3_stmt *st;
    out[0] = 0;
    if (sqlite3_open_v2(db, &d, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK &&
        sqlite3_prepare_v2(d, q, -1, &st, NULL) == SQLITE_OK) {
        if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0))
            snprintf(out, n, "%s", (const char *)sqlite3_column_text(st, 0));
        sqlite3_finalize(st);
    }
    sqlite3_close(d);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    size_t len = 0;
    char *plan = slurp_file(GN_SOURCE_DIR "/etc/plans/quick.json", &len);
    CHECK(plan != NULL);
    gn_err e;
    char db[300];
    snprintf(db, sizeof db, "%s/a.db", tmp);

    /* The template: a run submitted to start a day from now, so it is waiting (running,
     * no step done) when the core closes, as after a crash. */
    gn_core *c;
    CHECK(open_core(&c, db, &e) == 0);
    long long run = 0;
    CHECK(gn_core_submit(c, plan, len, (double)time(NULL) + 86400, &run, &e) == 0);
    CHECK(run == 1);
    /* While it holds the database, a second core is refused, naming this process. */
    gn_core *c2;
    gn_err e2;
    CHECK(open_core(&c2, db, &e2) == GN_ESTATE && c2 == NULL);
    char want[1200];
    snprintf(want, sizeof want,
             "%s: another goniod (pid %ld) is running on this session database (one daemon "
             "per database)",
             db, (long)getpid());
    CHECK_MSG(strcmp(e2.msg, want) == 0, "'%s'", e2.msg);
    gn_core_close(c);
    CHECK(db_scalar(db, "SELECT count(*) FROM run_state WHERE run_id=1 AND state='running'") == 1);
    long long nstreams = db_scalar(db, "SELECT count(*) FROM stream WHERE run_id=1");
    CHECK(nstreams >= 4); /* at least one primary, then dark, reference, monitor */
    char hash[64];
    text_of(db, "SELECT json_extract(meta, '$.hash') FROM run WHERE id=1", hash, sizeof hash);
    CHECK(strlen(hash) == 16);

    /* Samples past the checkpoint go; the run comes back paused at its step. Five primary
     * samples (counted as the writer would), the checkpoint after the third. */
    char edit[1024], v[300];
    snprintf(edit, sizeof edit,
             "INSERT INTO sample(id, stream_id, t, theta, phi, v0) VALUES"
             " (1, 1, 100.5, 10, 0, 1), (2, 1, 200.5, 20, 0, 2), (3, 1, 300.5, 30, 0, 3),"
             " (4, 1, 400.5, 40, 0, 4), (5, 1, 500.5, 50, 0, 5);"
             "UPDATE stream_count SET n=5 WHERE stream_id=1;"
             "UPDATE run_state SET step=5, last_seq=3 WHERE run_id=1;");
    variant(db, v, sizeof v, "ok.db", edit);
    CHECK(open_core(&c, v, &e) == 0);
    if (c) {
        gn_core_status st;
        gn_core_status_get(c, &st);
        CHECK_MSG(strcmp(st.state, GN_STATE_PAUSED) == 0 && strcmp(st.reason, "recovered") == 0,
                  "%s (%s)", st.state, st.reason);
        CHECK(st.run == 1 && st.step == 5 && st.samples == 3);
        CHECK(isnan(st.start_at)); /* the wait for start_at is not resumed */
        CHECK_MSG(st.clock >= 302, "clock %g", st.clock); /* ceil(300.5) + 1 */
        char line[256], pre[64];
        gn_core_status_line(c, line, sizeof line);
        snprintf(pre, sizeof pre, "run 1: step 5/%ld paused: recovered", st.steps);
        CHECK_MSG(strcmp(line, pre) == 0, "%s", line);
        snprintf(pre, sizeof pre, "recovered: run 1 paused at step 5");
        CHECK_MSG(strcmp(st.last_event, pre) == 0, "%s", st.last_event);
        json_t *runs = NULL;
        CHECK(gn_core_runs_json(c, &runs, &e) == 0);
        CHECK(json_array_size(runs) == 1);
        json_t *r0 = json_array_get(runs, 0);
        CHECK(json_integer_value(json_object_get(r0, "id")) == 1);
        CHECK(strcmp(json_string_value(json_object_get(r0, "state")), "paused") == 0);
        CHECK(strcmp(json_string_value(json_object_get(r0, "origin")), "goniod") == 0);
        CHECK(json_integer_value(json_object_get(r0, "streams")) == nstreams);
        json_decref(runs);
        /* Paused after recovery: a pause is refused, an abort ends it. */
        CHECK(gn_core_pause(c, 0, &e) == GN_ESTATE);
        gn_err_clear(&e);
        CHECK(gn_core_abort(c, &e) == 0);
        CHECK(wait_state(c, GN_STATE_ABORTED, 10) == 0);
        gn_core_close(c);
    }
    CHECK(db_scalar(v, "SELECT count(*) FROM sample") == 3);
    CHECK(db_scalar(v, "SELECT max(id) FROM sample") == 3);
    CHECK(db_scalar(v, "SELECT n FROM stream_count WHERE stream_id=1") == 3);
    CHECK(db_scalar(v, "SELECT count(*) FROM event WHERE kind='recovered'") == 1);
    CHECK(db_scalar(v, "SELECT count(*) FROM run_state WHERE state='aborted'") == 1);
    /* Nothing to recover any more: the next start is idle. */
    CHECK(open_core(&c, v, &e) == 0);
    if (c) {
        gn_core_status st;
        gn_core_status_get(c, &st);
        CHECK(strcmp(st.state, GN_STATE_IDLE) == 0 && st.run == 0);
        char line[64];
        gn_core_status_line(c, line, sizeof line);
        CHECK(strcmp(line, "idle") == 0);
        gn_core_close(c);
    }

    /* Interrupted after its last step but before "done" was recorded: it comes back
     * paused at step N of N, and resuming has nothing left to measure: done, nothing
     * added (the steps count is the one stored with the run). */
    long long nsteps = db_scalar(db, "SELECT json_extract(meta, '$.steps') FROM run WHERE id=1");
    CHECK(nsteps > 0);
    snprintf(edit, sizeof edit, "UPDATE run_state SET step=%lld WHERE run_id=1", nsteps);
    variant(db, v, sizeof v, "last.db", edit);
    CHECK(open_core(&c, v, &e) == 0);
    if (c) {
        gn_core_status st;
        gn_core_status_get(c, &st);
        CHECK(strcmp(st.state, GN_STATE_PAUSED) == 0 && st.step == nsteps && st.steps == nsteps);
        CHECK(gn_core_resume(c, &e) == 0);
        CHECK(wait_state(c, GN_STATE_DONE, 30) == 0);
        gn_core_status_get(c, &st);
        CHECK(st.step == nsteps && st.samples == 0 && st.progress == 1);
        gn_core_close(c);
    }
    CHECK(db_scalar(v, "SELECT count(*) FROM sample") == 0);
    CHECK(db_scalar(v, "SELECT count(*) FROM run_state WHERE state='done'") == 1);

    /* What refuses the start. */
    variant(db, v, sizeof v, "garbled.db", "UPDATE run SET plan='{\"sample\":' WHERE id=1");
    refused(v, "run 1: stored plan unreadable: plan:1:10: unexpected token near end of file");
    variant(db, v, sizeof v, "noplan.db", "UPDATE run SET plan=NULL WHERE id=1");
    refused(v, "run 1: stored plan unreadable");
    variant(db, v, sizeof v, "badkey.db",
            "UPDATE run SET plan=json_set(plan, '$.colour', 1) WHERE id=1");
    refused(v, "run 1: stored plan unreadable: plan: $.colour: unknown key");
    variant(db, v, sizeof v, "hash.db",
            "UPDATE run SET meta=json_set(meta, '$.hash', '0123456789abcdef') WHERE id=1");
    snprintf(want, sizeof want, "run 1: plan hash %s does not match the stored 0123456789abcdef",
             hash);
    refused(v, want);
    variant(db, v, sizeof v, "nometa.db", "UPDATE run SET meta=NULL WHERE id=1");
    snprintf(want, sizeof want, "run 1: plan hash %s does not match the stored (none)", hash);
    refused(v, want);
    /* The plan edited (another sample name): it compiles to the same program, but the
     * hash covers the plan text, so it differs from the stored one. */
    variant(db, v, sizeof v, "edited.db",
            "UPDATE run SET plan=json_set(plan, '$.sample.name', 'other') WHERE id=1");
    {
        gn_core *cc;
        gn_err ee;
        CHECK(open_core(&cc, v, &ee) == GN_EDB && cc == NULL);
        snprintf(want, sizeof want, "%s: run 1: plan hash ", v);
        char tail[128];
        snprintf(tail, sizeof tail, " does not match the stored %s", hash);
        size_t w = strlen(want);
        CHECK_MSG(strncmp(ee.msg, want, w) == 0 && strlen(ee.msg) == w + 16 + strlen(tail) &&
                  strcmp(ee.msg + w + 16, tail) == 0 && strncmp(ee.msg + w, hash, 16) != 0,
                  "%s", ee.msg);
    }
    variant(db, v, sizeof v, "nostream.db",
            "DELETE FROM stream WHERE id=(SELECT max(id) FROM stream WHERE run_id=1)");
    snprintf(want, sizeof want, "run 1: %lld streams, expected %lld", nstreams - 1, nstreams);
    refused(v, want);
    variant(db, v, sizeof v, "nostreams.db", "DELETE FROM stream WHERE run_id=1");
    snprintf(want, sizeof want, "run 1: 0 streams, expected %lld", nstreams);
    refused(v, want);
    /* Nothing was changed by a refused start. */
    CHECK(db_scalar(v, "SELECT count(*) FROM run_state WHERE state='running'") == 1);

    /* Runs that are not recovered: finished ones, and those of another origin. */
    variant(db, v, sizeof v, "import.db", "UPDATE run SET origin='import' WHERE id=1");
    CHECK(open_core(&c, v, &e) == 0);
    if (c) {
        gn_core_status st;
        gn_core_status_get(c, &st);
        CHECK(strcmp(st.state, GN_STATE_IDLE) == 0 && st.run == 0);
        gn_core_close(c);
    }
    variant(db, v, sizeof v, "failed.db", "UPDATE run_state SET state='failed' WHERE run_id=1");
    CHECK(open_core(&c, v, &e) == 0);
    if (c) {
        gn_core_status st;
        gn_core_status_get(c, &st);
        CHECK(strcmp(st.state, GN_STATE_IDLE) == 0 && st.run == 0);
        gn_core_close(c);
    }
    /* The latest interrupted goniod run is the one recovered. */
    variant(db, v, sizeof v, "two.db", NULL);
    CHECK(open_core(&c, v, &e) == 0);
    if (c) {
        CHECK(gn_core_abort(c, &e) == 0);
        CHECK(wait_state(c, GN_STATE_ABORTED, 10) == 0);
        CHECK(gn_core_submit(c, plan, len, (double)time(NULL) + 86400, &run, &e) == 0);
        CHECK(run == 2);
        gn_core_close(c);
    }
    CHECK(open_core(&c, v, &e) == 0);
    if (c) {
        gn_core_status st;
        gn_core_status_get(c, &st);
        CHECK(strcmp(st.state, GN_STATE_PAUSED) == 0 && st.run == 2 && st.step == 0);
        gn_core_close(c);
    }

    /* A database from a newer gonio: the store's refusal, untouched. */
    variant(db, v, sizeof v, "newer.db", "PRAGMA user_version=99");
    gn_core *cn;
    CHECK(open_core(&cn, v, &e) == GN_EDB && cn == NULL);
    snprintf(want, sizeof want, "%s: schema version 99 is newer than this gonio understands (%d)",
             v, GN_STORE_SCHEMA_VERSION);
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    CHECK(db_scalar(v, "PRAGMA user_version") == 99);

    free(plan);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_recover");
}
