/* test_process.c — `gonio process RUN --db DB` through the real binary on a synthetic
 * goniod capture (walter-iso-like, θi 30° and 60°, both hemispheres): every stage runs
 * and stores artifacts with plausible metrics (the fit recovers αr, αt, η within 3 %, the
 * exports exist with their byte counts); a second invocation skips every stage and adds
 * no artifact row; deleting one raw sample reruns normalise and fit; a deleted export
 * file reruns the exports only; --force reruns all; an imported, already normalised run
 * skips normalise and fits; bad run ids, runs with nothing to process and bad --export
 * values fail with one line and the README's exit codes. */
#include "check.h"
#include "cli_run.h"
#include "normtest.h"

#include <jansson.h>
#include <sqlite3.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

static cli_result r;

/* Coarse trees (the ttree stage's and the RADIANCE export's): what this test checks does
 * not depend on their accuracy, and at the defaults (0.05, 440 kB a component) each
 * invocation that builds them takes half a minute. */
#define TREE_OPTS "--tree-budget 0.3 --max-tree-bytes 50000"

static json_t *stage_of(json_t *o, const char *name)
{
    size_t k;
    json_t *s;
    json_array_foreach(json_object_get(o, "stages"), k, s)
    {
        const char *n = json_string_value(json_object_get(s, "name"));
        if (n && strcmp(n, name) == 0)
            return s;
    }
    return NULL;
}

static const char *status_of(json_t *o, const char *name)
{
    const char *s = o ? json_string_value(json_object_get(stage_of(o, name), "status")) : NULL;
    return s ? s : "?";
}

static long long sql_int(const char *db, const char *sql)
{
    sqlite3 *h = NULL;
    long long v = -1;
    if (sqlite3_open_v2(db, &h, SQLITE_OPEN_READWRITE, NULL) == SQLITE_OK) {
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(h, sql, -1, &st, NULL) == SQLITE_OK) {
            int step = sqlite3_step(st);
            if (step == SQLITE_ROW)
                v = sqlite3_column_int64(st, 0);
            else if (step == SQLITE_DONE)
                v = sqlite3_changes(h);
        }
        sqlite3_finalize(st);
    }
    sqlite3_close(h);
    return v;
}

/* gonio process ... --json, parsed (NULL on a non-zero exit). */
static json_t *process(const char *tmp, const char *args)
{
    cli_run(&r, tmp, "process %s " TREE_OPTS " --json", args);
    if (r.status != 0) {
        fprintf(stderr, "gonio process %s: exit %d: %s\n", args, r.status, r.err);
        return NULL;
    }
    json_error_t je;
    json_t *o = json_loads(r.out, 0, &je);
    if (!o)
        fprintf(stderr, "gonio process %s: bad JSON: %s\n%s\n", args, je.text, r.out);
    return o;
}

static void check_fit(json_t *o)
{
    json_t *p = json_object_get(o, "parameters");
    double ar = json_number_value(json_object_get(p, "alpha_r"));
    double at = json_number_value(json_object_get(p, "alpha_t"));
    double eta = json_number_value(json_object_get(p, "eta_o")) /
                 json_number_value(json_object_get(p, "eta_i"));
    fprintf(stderr, "fit: alpha_r %.5f alpha_t %.5f eta %.5f\n", ar, at, eta);
    CHECK_NEAR(ar, 0.15, 0.03, 0);
    CHECK_NEAR(at, 0.25, 0.03, 0);
    CHECK_NEAR(eta, 1.5, 0.03, 0);
}

static const char *const export_files[] = {"walter.cal", "walter.radiance.xml", "walter.rad",
                                           "walter.mitsuba.xml", "walter.pbrt", "walter.gltf"};

int main(void)
{
    /* the content hash is FNV-1a 64: the published test vectors */
    gn_hash hh;
    gn_hash_init(&hh);
    CHECK(hh.h == 0xcbf29ce484222325ull);
    gn_hash_bytes(&hh, "a", 1);
    CHECK(hh.h == 0xaf63dc4c8601ec8cull);
    gn_hash_init(&hh);
    gn_hash_bytes(&hh, "foobar", 6);
    CHECK(hh.h == 0x85944171f73967e8ull);
    char hex[17];
    gn_hash_hex(hh.h, hex);
    CHECK(strcmp(hex, "85944171f73967e8") == 0);

    const char *tmp = GN_BINARY_DIR "/test_process.d";
    mkdir(tmp, 0777);
    CHECK(chdir(tmp) == 0); /* the default --out is relative to the current directory */
    char db[512], args[1024], path[1024], sql[512];
    snprintf(db, sizeof db, "%s/cap.db", tmp);
    gn_walter_params p = {.model = GN_MODEL_WALTER,
                          .kd = 0.05,
                          .ksr = 0.2,
                          .f0r = 0.04,
                          .alpha_r = 0.15,
                          .kst = 0.5,
                          .f0t = 0.04,
                          .alpha_t = 0.25,
                          .eta_i = 1,
                          .eta_o = 1.5,
                          .kdt = 0};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    static const double ti[] = {30, 60};
    cap_spec sp;
    cap_defaults(&sp);
    sp.model = &m;
    sp.n_inc = 2;
    sp.theta_i = ti;
    sp.dtheta = 2;
    sp.dphi = 4;
    sp.ref_every = 10;
    sp.dark_every = 15;
    sp.flag_frac = 0.005;
    cap_out co;
    CHECK(cap_build(db, &sp, &co) == 0);
    long long run = co.run;
    char outdir[600];
    snprintf(outdir, sizeof outdir, "%s/gonio-run-%lld", tmp, run);

    /* 1. every stage runs (default --out gonio-run-RUN, default exports all) */
    snprintf(args, sizeof args, "%lld --db %s", run, db);
    json_t *o = process(tmp, args);
    CHECK(o != NULL);
    CHECK(strcmp(status_of(o, "normalise"), "ran") == 0);
    CHECK(strcmp(status_of(o, "fit"), "ran") == 0);
    CHECK(strcmp(status_of(o, "export"), "ran") == 0);
    CHECK(strcmp(status_of(o, "interp"), "ran") == 0);
    CHECK(strcmp(status_of(o, "ttree"), "ran") == 0);
    /* normalise, fit, four exports, the interpolant, the tree */
    CHECK(json_integer_value(json_object_get(o, "artifacts_added")) == 8);
    json_t *nm = json_array_get(json_object_get(stage_of(o, "normalise"), "metrics"), 0);
    CHECK(json_integer_value(json_object_get(nm, "samples")) == (json_int_t)co.primary);
    CHECK(json_integer_value(json_object_get(nm, "streams")) == 4);
    CHECK(json_integer_value(json_object_get(nm, "references")) >= 3);
    CHECK(json_integer_value(json_object_get(nm, "darks")) > 0);
    double lo = json_number_value(json_object_get(json_object_get(nm, "drift"), "min_rel"));
    double hi = json_number_value(json_object_get(json_object_get(nm, "drift"), "max_rel"));
    CHECK_MSG(lo < 1 && hi > 1 && hi - lo > 0.02 && hi - lo < 0.06, "drift %g..%g", lo, hi);
    CHECK(strlen(json_string_value(json_object_get(nm, "input_hash"))) == 16);
    json_t *fm = json_array_get(json_object_get(stage_of(o, "fit"), "metrics"), 0);
    json_t *held = json_object_get(fm, "held_out");
    CHECK(json_integer_value(json_object_get(held, "n")) > 0);
    CHECK(json_number_value(json_object_get(held, "rel_rms")) > 0 &&
          json_number_value(json_object_get(held, "rel_rms")) < 0.2);
    CHECK(json_number_value(json_object_get(held, "log_rms")) > 0 &&
          json_number_value(json_object_get(held, "log_rms")) < 0.1);
    CHECK(json_integer_value(json_object_get(fm, "dropped_flagged")) == (json_int_t)co.flagged);
    CHECK(json_is_object(json_object_get(fm, "parameters")));
    CHECK(json_number_value(json_object_get(stage_of(o, "fit"), "wall_s")) > 0);
    CHECK(json_integer_value(json_object_get(stage_of(o, "fit"), "peak_rss_kb")) > 0);
    check_fit(o);
    json_t *xm = json_object_get(stage_of(o, "export"), "metrics");
    CHECK(json_array_size(xm) == 4);
    long long bytes = 0;
    size_t k;
    json_t *x;
    json_array_foreach(xm, k, x)
    {
        bytes += json_integer_value(json_object_get(x, "bytes"));
    }
    long long disk = 0;
    for (size_t f = 0; f < 6; f++) {
        snprintf(path, sizeof path, "%s/export/%s", outdir, export_files[f]);
        struct stat st;
        CHECK_MSG(stat(path, &st) == 0 && st.st_size > 0, "%s", path);
        disk += st.st_size;
    }
    CHECK(bytes == disk && bytes > 0);
    /* the tree options reached both trees */
    json_array_foreach(xm, k, x)
    {
        json_t *tr = json_object_get(x, "tree");
        if (strcmp(json_string_value(json_object_get(x, "target")), "radiance") != 0)
            continue;
        CHECK(json_number_value(json_object_get(tr, "budget")) == 0.3);
        CHECK(json_integer_value(json_object_get(tr, "cap")) == 50000);
        CHECK(json_integer_value(json_object_get(tr, "max_component_bytes")) <= 50000);
    }
    json_t *tsm = json_array_get(json_object_get(stage_of(o, "ttree"), "metrics"), 0);
    CHECK(json_number_value(json_object_get(tsm, "error_budget")) == 0.3);
    snprintf(path, sizeof path, "%s/fit.json", outdir);
    CHECK(access(path, F_OK) == 0);
    json_decref(o);
    /* the rows in the database */
    snprintf(sql, sizeof sql, "SELECT count(*) FROM artifact WHERE run_id=%lld", run);
    CHECK(sql_int(db, sql) == 8);
    snprintf(sql, sizeof sql,
             "SELECT count(*) FROM artifact WHERE run_id=%lld AND wall_s > 0 AND peak_rss_kb > 0 "
             "AND json_extract(metrics,'$.input_hash') IS NOT NULL",
             run);
    CHECK(sql_int(db, sql) == 8);
    snprintf(sql, sizeof sql,
             "SELECT count(*) FROM artifact WHERE run_id=%lld AND stage='fit' AND "
             "json_extract(CAST(content AS TEXT),'$.parameters.alpha_r') > 0 AND path LIKE "
             "'%%/fit.json'",
             run);
    CHECK(sql_int(db, sql) == 1);

    /* 2. again: nothing changed, nothing runs, no rows */
    cli_run(&r, tmp, "process %lld --db %s " TREE_OPTS, run, db);
    CHECK_MSG(r.status == 0, "%s", r.err);
    CHECK(strstr(r.out, "normalise  unchanged") && strstr(r.out, "fit        unchanged") &&
          strstr(r.out, "export     unchanged") && strstr(r.out, "interp     unchanged") &&
          strstr(r.out, "ttree      unchanged") && strstr(r.out, "alpha_r 0.1"));
    CHECK(strstr(r.out, "0 artifacts added") != NULL);
    snprintf(sql, sizeof sql, "SELECT count(*) FROM artifact WHERE run_id=%lld", run);
    CHECK(sql_int(db, sql) == 8);
    CHECK(r.err[0] == 0); /* quiet when stderr is not a terminal */

    /* 3. a deleted export file reruns the exports only */
    snprintf(path, sizeof path, "%s/export/walter.pbrt", outdir);
    CHECK(unlink(path) == 0);
    o = process(tmp, args);
    CHECK(o && strcmp(status_of(o, "normalise"), "unchanged") == 0 &&
          strcmp(status_of(o, "fit"), "unchanged") == 0 &&
          strcmp(status_of(o, "export"), "ran") == 0);
    CHECK(access(path, F_OK) == 0);
    json_decref(o);

    /* 4. a changed raw stream (one sample deleted) reruns normalise and then the fit */
    snprintf(sql, sizeof sql,
             "DELETE FROM sample WHERE id=(SELECT max(s.id) FROM sample s JOIN stream t ON "
             "t.id=s.stream_id WHERE t.run_id=%lld AND t.kind='primary' AND t.quantity='raw')",
             run);
    CHECK(sql_int(db, sql) == 1);
    o = process(tmp, args);
    CHECK(o && strcmp(status_of(o, "normalise"), "ran") == 0 &&
          strcmp(status_of(o, "fit"), "ran") == 0 && strcmp(status_of(o, "export"), "ran") == 0);
    nm = json_array_get(json_object_get(stage_of(o, "normalise"), "metrics"), 0);
    CHECK(json_integer_value(json_object_get(nm, "samples")) == (json_int_t)co.primary - 1);
    json_decref(o);

    /* 5. --force reruns all, and a subset of exports is its own input */
    snprintf(args, sizeof args, "%lld --db %s --force --export pbrt --export gltf", run, db);
    o = process(tmp, args);
    CHECK(o && strcmp(status_of(o, "normalise"), "ran") == 0 &&
          strcmp(status_of(o, "fit"), "ran") == 0 && strcmp(status_of(o, "export"), "ran") == 0);
    CHECK(o && json_integer_value(json_object_get(o, "artifacts_added")) == 6);
    if (o)
        check_fit(o);
    json_decref(o);
    snprintf(args, sizeof args, "%lld --db %s --export gltf --export pbrt", run, db);
    o = process(tmp, args);
    CHECK(o && json_integer_value(json_object_get(o, "artifacts_added")) == 0);
    json_decref(o);

    /* 6. errors: one line, exit 1 for failures, 2 for usage */
    cli_run(&r, tmp, "process 99 --db %s", db);
    CHECK(r.status == 1 && strstr(r.err, "no run 99") &&
          strchr(r.err, '\n') == strrchr(r.err, '\n'));
    cli_run(&r, tmp, "process %lld --db %s --tree-budget 0", run, db);
    CHECK(r.status == 2 && strstr(r.err, "--tree-budget: expected a number in (0, 1]"));
    cli_run(&r, tmp, "process %lld --db %s --max-tree-bytes 5k", run, db);
    CHECK(r.status == 2 && strstr(r.err, "--max-tree-bytes: expected an integer"));
    cli_run(&r, tmp, "process %lld --db %s --export povray", run, db);
    CHECK(r.status == 2 && strstr(r.err, "--export povray") &&
          strchr(r.err, '\n') == strrchr(r.err, '\n'));
    cli_run(&r, tmp, "process x --db %s", db);
    CHECK(r.status == 2);
    cli_run(&r, tmp, "process %lld", run);
    CHECK(r.status == 2 && strstr(r.err, "--db is required"));
    cli_run(&r, tmp, "process 1 --db %s/none.db", tmp);
    CHECK(r.status == 1 && strstr(r.err, "no such session database"));
    cli_run(&r, tmp, "process --help");
    CHECK(r.status == 0 && strstr(r.out, "usage: gonio process"));
    /* an imported run with nothing normalised */
    gn_store *s = NULL;
    int64_t empty = 0;
    gn_run_new rn = {.origin = "import", .sample_name = "empty", .state = "done"};
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0 &&
          gn_store_run_create(s, &rn, &empty, &e) == 0);
    gn_store_close(s);
    cli_run(&r, tmp, "process %lld --db %s", (long long)empty, db);
    CHECK_MSG(r.status == 1 && strstr(r.err, "not a goniod capture") &&
                  strchr(r.err, '\n') == strrchr(r.err, '\n'),
              "%s", r.err);
    snprintf(path, sizeof path, "%s/gonio-run-%lld", tmp, (long long)empty);
    CHECK(access(path, F_OK) != 0); /* a refused run leaves no output directory */

    /* 7. an imported run that is already normalised: normalise not needed, fit runs. Its
     * source: a second capture without flagged samples (Mountain files carry no flags),
     * normalised and exported as Mountain files. */
    char mdir[600], db2[600], db3[600];
    snprintf(mdir, sizeof mdir, "%s/mountain", tmp);
    snprintf(db2, sizeof db2, "%s/imported.db", tmp);
    snprintf(db3, sizeof db3, "%s/clean.db", tmp);
    cap_remove(db2);
    sp.flag_frac = 0;
    CHECK(cap_build(db3, &sp, &co) == 0);
    cli_run(&r, tmp, "normalise %lld --db %s", (long long)co.run, db3);
    CHECK_MSG(r.status == 0, "%s", r.err);
    cli_run(&r, tmp, "export mountain %lld --db %s --dir %s", (long long)co.run, db3, mdir);
    CHECK_MSG(r.status == 0, "%s", r.err);
    cli_run(&r, tmp,
            "import mountain %s/r_30_000.txt %s/t_30_000.txt %s/r_60_000.txt "
            "%s/t_60_000.txt --db %s",
            mdir, mdir, mdir, mdir, db2);
    CHECK_MSG(r.status == 0, "%s", r.err);
    snprintf(args, sizeof args, "1 --db %s --out %s/imported --export radiance", db2, tmp);
    o = process(tmp, args);
    CHECK(o && strcmp(status_of(o, "normalise"), "not needed") == 0 &&
          strcmp(status_of(o, "fit"), "ran") == 0 && strcmp(status_of(o, "export"), "ran") == 0);
    CHECK(o && strstr(json_string_value(json_object_get(stage_of(o, "normalise"), "note")),
                      "already normalised"));
    CHECK(o && json_integer_value(json_object_get(o, "artifacts_added")) == 4);
    if (o)
        check_fit(o);
    json_decref(o);
    o = process(tmp, args);
    CHECK(o && strcmp(status_of(o, "fit"), "unchanged") == 0 &&
          json_integer_value(json_object_get(o, "artifacts_added")) == 0);
    json_decref(o);
    if (!getenv("GN_TEST_KEEP")) { /* GN_TEST_KEEP=1: leave the databases for a look */
        cap_remove(db3);
        cap_remove(db2);
        cap_remove(db);
    }
    return check_done("test_process");
}
