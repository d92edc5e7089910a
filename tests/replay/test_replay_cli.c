/* test_replay_cli.c — `gonio replay` end to end. goniod's core records the quick plan on
 * the simulator (virtual clock, [instrument] record = 1); then the gonio binary:
 *  - --transcript replays it identically, every record used (the count checked against
 *    the database's own count);
 *  - a changed instrument (a wider shadow cone: the sequencer commands other tracks) and a
 *    transcript whose one recorded move differs from what the sequencer sends are both
 *    caught, naming the device, the operation and the record;
 *  - --sim measures the run again with an interpolant of its samples as the sample: the
 *    same number of raw samples at the same axis positions (same plan and instrument on a
 *    virtual clock), values within a few % of the first measurement;
 *  - bad invocations: usage errors (exit 2), a missing run, a run with no transcript. */
#include "check.h"
#include "core/core_util.h"
#include "daemon.h"
#include "post.h"

#include <math.h>
#include <stdarg.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const char *const gonio = GN_BINARY_DIR "/cli/gonio";
static char dir[] = "/tmp/gn-test-replay-XXXXXX";

/* Measure the quick plan into db on the simulator; returns the core's primary count. */
static long long record(const char *db, int rec)
{
    gn_core_cfg cfg = {.db_path = db,
                       .clock_virtual = 1,
                       .record = rec,
                       .commit_interval = 0.1,
                       .suspend_retry_s = 30,
                       .max_retries = 3};
    gn_core *c = NULL;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_core_open(&c, &cfg, &e) == 0, "%s", e.msg);
    if (!c)
        return -1;
    size_t plan_len = 0;
    char *plan = slurp_file(GN_SOURCE_DIR "/etc/plans/quick.json", &plan_len);
    long long run = 0;
    CHECK_MSG(plan && gn_core_submit(c, plan, strlen(plan), NAN, &run, &e) == 0, "%s", e.msg);
    free(plan);
    gn_core_status st;
    for (int k = 0; k < 60000; k++) {
        gn_core_status_get(c, &st);
        if (!strcmp(st.state, GN_STATE_DONE) || !strcmp(st.state, GN_STATE_FAILED))
            break;
        struct timespec ts = {0, 2000000};
        nanosleep(&ts, NULL);
    }
    CHECK_MSG(!strcmp(st.state, GN_STATE_DONE), "state %s (%s)", st.state, st.reason);
    gn_core_close(c);
    return st.samples;
}

/* Run a shell command; its stdout into out, the exit status returned. */
static int run(char *out, size_t cap, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int run(char *out, size_t cap, const char *fmt, ...)
{
    char cmd[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    FILE *p = popen(cmd, "r");
    if (!p)
        return -1;
    size_t n = fread(out, 1, cap - 1, p);
    out[n] = 0;
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void exec_sql(const char *db, const char *sql)
{
    sqlite3 *h = NULL;
    CHECK(sqlite3_open(db, &h) == SQLITE_OK);
    char *err = NULL;
    CHECK_MSG(sqlite3_exec(h, sql, NULL, NULL, &err) == SQLITE_OK, "%s", err ? err : "?");
    sqlite3_free(err);
    sqlite3_close(h);
}

/* Raw primary samples of run 1 ordered by id: axes and value, compared across databases. */
typedef struct raw {
    double ax[4], v;
} raw;

static size_t raws(const char *db, raw **out)
{
    sqlite3 *h = NULL;
    *out = NULL;
    size_t n = 0, cap = 0;
    if (sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL) != SQLITE_OK)
        return 0;
    sqlite3_stmt *st = NULL;
    sqlite3_prepare_v2(
        h,
        "SELECT ax1, ax2, ax3, ax4, v0 FROM sample JOIN stream s ON s.id = stream_id "
        "WHERE s.run_id = 1 AND s.kind = 'primary' AND s.quantity = 'raw' "
        "ORDER BY sample.id",
        -1, &st, NULL);
    while (st && sqlite3_step(st) == SQLITE_ROW) {
        if (n == cap) {
            cap = cap ? 2 * cap : 4096;
            *out = realloc(*out, cap * sizeof **out);
        }
        for (int k = 0; k < 4; k++)
            (*out)[n].ax[k] = sqlite3_column_double(st, k);
        (*out)[n++].v = sqlite3_column_double(st, 4);
    }
    sqlite3_finalize(st);
    sqlite3_close(h);
    return n;
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(void)
{
    CHECK(mkdtemp(dir) != NULL);
    char db[256], db2[256], db3[256], ini[256], out[65536];
    snprintf(db, sizeof db, "%s/s.db", dir);
    snprintf(db2, sizeof db2, "%s/again.db", dir);
    snprintf(db3, sizeof db3, "%s/norec.db", dir);
    snprintf(ini, sizeof ini, "%s/changed.ini", dir);
    long long primary = record(db, 1);
    CHECK(primary > 1000);

    /* The transcript: all eight devices, every record of the run. */
    long long nrec = db_scalar(db, "SELECT count(*) FROM transcript WHERE run_id = 1");
    CHECK_MSG(nrec > 1000, "%lld records", nrec);
    CHECK(db_scalar(db, "SELECT count(DISTINCT device) FROM transcript") == 8);
    CHECK(db_scalar(db, "SELECT count(*) FROM transcript WHERE t_end < t") == 0);

    /* (1) Identical. */
    int rc = run(out, sizeof out, "%s replay 1 --db %s --transcript", gonio, db);
    CHECK_MSG(rc == 0, "exit %d: %s", rc, out);
    char want[128];
    snprintf(want, sizeof want, "identical: %lld exchanges replayed, %lld samples", nrec, primary);
    CHECK_MSG(strncmp(out, want, strlen(want)) == 0, "got '%s' want '%s'", out, want);
    rc = run(out, sizeof out, "%s replay 1 --db %s --transcript --json", gonio, db);
    CHECK_MSG(rc == 0 && strstr(out, "\"outcome\":\"identical\""), "%s", out);

    /* (2) A changed instrument: the shadow cone grows, tracks lose waypoints. */
    FILE *f = fopen(ini, "w");
    CHECK(f != NULL);
    fputs("[reach]\nshadow_cone = 12\n", f);
    fclose(f);
    rc = run(out, sizeof out, "%s replay 1 --db %s --transcript --config %s", gonio, db, ini);
    CHECK_MSG(rc == 1 && strncmp(out, "diverged", 8) == 0 && strstr(out, "device "), "exit %d: %s",
              rc, out);

    /* (3) One recorded move differs from what the sequencer commands. */
    long long seq = db_scalar(db, "SELECT seq FROM transcript WHERE run_id = 1 AND op = 'move_abs' "
                               "AND device = 'det_axis2' ORDER BY seq LIMIT 1 OFFSET 5");
    long long idx = 0;
    char sql[512];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM transcript WHERE run_id = 1 AND seq < %lld",
             seq);
    idx = db_scalar(db, sql);
    snprintf(sql, sizeof sql,
             "UPDATE transcript SET request = json_set(request, '$.target', "
             "json_extract(request, '$.target') + 1) WHERE seq = %lld",
             seq);
    CHECK(seq > 0 && idx > 0);
    exec_sql(db, sql);
    rc = run(out, sizeof out, "%s replay 1 --db %s --transcript", gonio, db);
    snprintf(want, sizeof want, "device det_axis2: record %lld at t=", idx);
    CHECK_MSG(rc == 1 && strstr(out, want) && strstr(out, "recorded op move_abs"), "exit %d: %s",
              rc, out);
    snprintf(sql, sizeof sql,
             "UPDATE transcript SET request = json_set(request, '$.target', "
             "json_extract(request, '$.target') - 1) WHERE seq = %lld",
             seq);
    exec_sql(db, sql);
    rc = run(out, sizeof out, "%s replay 1 --db %s --transcript", gonio, db);
    CHECK_MSG(rc == 0, "restored: exit %d: %s", rc, out);

    /* (4) --sim: the run measured again with its interpolant as the sample. */
    rc = run(out, sizeof out, "%s replay 1 --db %s --sim --out %s --json", gonio, db, db2);
    CHECK_MSG(rc == 0 && strstr(out, "\"state\":\"done\""), "exit %d: %s", rc, out);
    raw *a = NULL, *b = NULL;
    size_t na = raws(db, &a), nb = raws(db2, &b);
    CHECK_MSG(na == (size_t)primary && nb == na, "%zu and %zu raw samples, %lld", na, nb, primary);
    size_t same_ax = 0, nrel = 0;
    double *rel = malloc((na ? na : 1) * sizeof *rel);
    for (size_t k = 0; k < na && k < nb; k++) {
        int same = 1;
        for (int j = 0; j < 4; j++)
            same &= a[k].ax[j] == b[k].ax[j];
        same_ax += same;
        if (a[k].v > 0.05) /* µA: well above the dark and the noise floor */
            rel[nrel++] = fabs(b[k].v / a[k].v - 1);
    }
    CHECK_MSG(same_ax == na, "%zu of %zu samples at the same axis positions", same_ax, na);
    CHECK(nrel > 100);
    qsort(rel, nrel, sizeof *rel, cmp_dbl);
    double med = nrel ? rel[nrel / 2] : 1;
    printf("re-measurement: %zu samples, median |ratio - 1| = %.4f over %zu bright ones\n", na, med,
           nrel);
    CHECK_MSG(med < 0.05, "median relative difference %.4f", med);
    free(rel);
    free(a);
    free(b);

    /* (5) Bad invocations. */
    CHECK(run(out, sizeof out, "%s replay 1 --db %s 2>/dev/null", gonio, db) == 2);
    CHECK(run(out, sizeof out, "%s replay 1 --db %s --transcript --sim 2>/dev/null", gonio, db) ==
          2);
    CHECK(run(out, sizeof out, "%s replay 1 --db %s --transcript --plan x.json 2>/dev/null", gonio,
              db) == 2);
    CHECK(run(out, sizeof out, "%s replay 1 --transcript 2>/dev/null", gonio) == 2);
    rc = run(out, sizeof out, "%s replay 99 --db %s --transcript 2>&1", gonio, db);
    CHECK_MSG(rc == 1 && strstr(out, "no run 99"), "exit %d: %s", rc, out);
    CHECK(record(db3, 0) > 1000);
    rc = run(out, sizeof out, "%s replay 1 --db %s --transcript 2>&1", gonio, db3);
    CHECK_MSG(rc == 1 && strstr(out, "has no transcript"), "exit %d: %s", rc, out);

    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", dir);
    return check_done("test_replay_cli");
}
