/* test_onfault.c — every on_fault action for the fault classes, through the core on the
 * virtual clock (the table at the top of daemon/seq.c):
 *   device fault inside a step: fail → failed; skip → done with that one step missing and
 *     nothing else; flag → done with that step's partial samples kept and marked;
 *   dead lamp (inside a step, then in every preparation): skip and flag → failed after the
 *     retries (no step passes unmeasured because the preparation cannot run);
 *   saturation after a step: skip → done, one step missing;
 *   monitor drift after a step: fail → failed.
 * The independent oracle is a clean run of the same plan: primary samples counted per
 * (stream, θo track) — the plan's tracks are at constant θo — must match bucket by bucket,
 * except one bucket (the faulty step) that may only be smaller. */
#include "check.h"
#include "sim.h"
#include "core_util.h"

#include <math.h>

static char tmp[] = "/tmp/gn-test-onfault-XXXXXX";
static const char *const quick_lamp = "[lamp]\nwarmup_tau = 2\n";

#define NB 4096
typedef struct buckets {
    long long key[NB], n[NB];
    int used;
} buckets;

/* Primary samples per (stream id, θo rounded to 1°: the tracks are 10° apart, and θo
 * along a track wanders by a few hundredths between the profile's waypoints). */
static void load_buckets(const char *db, buckets *b, const char *where)
{
    memset(b, 0, sizeof *b);
    sqlite3 *d;
    sqlite3_stmt *st;
    char sql[400];
    snprintf(sql, sizeof sql,
             "SELECT x.stream_id * 1000 + CAST(round(x.theta) AS INTEGER), count(*) "
             "FROM sample x JOIN stream s ON s.id = x.stream_id WHERE s.kind='primary' %s "
             "GROUP BY 1 ORDER BY 1",
             where);
    if (sqlite3_open_v2(db, &d, SQLITE_OPEN_READONLY, NULL) != SQLITE_OK ||
        sqlite3_prepare_v2(d, sql, -1, &st, NULL) != SQLITE_OK) {
        CHECK_MSG(0, "%s: %s", db, sqlite3_errmsg(d));
        sqlite3_close(d);
        return;
    }
    while (sqlite3_step(st) == SQLITE_ROW && b->used < NB) {
        b->key[b->used] = sqlite3_column_int64(st, 0);
        b->n[b->used++] = sqlite3_column_int64(st, 1);
    }
    sqlite3_finalize(st);
    sqlite3_close(d);
}

static long long bucket_of(const buckets *b, long long key)
{
    for (int k = 0; k < b->used; k++)
        if (b->key[k] == key)
            return b->n[k];
    return 0;
}

/* got against the clean reference: no bucket larger, no new bucket, and exactly `nlow`
 * buckets smaller (-1: at most one). Returns the key of the (last) smaller bucket, or -1. */
static long long compare(const char *name, const buckets *ref, const buckets *got, int nlow)
{
    int low = 0;
    long long which = -1;
    for (int k = 0; k < got->used; k++)
        CHECK_MSG(bucket_of(ref, got->key[k]) >= got->n[k],
                  "%s: bucket %lld has %lld samples, the clean run %lld", name, got->key[k],
                  got->n[k], bucket_of(ref, got->key[k]));
    for (int k = 0; k < ref->used; k++)
        if (bucket_of(got, ref->key[k]) < ref->n[k]) {
            low++, which = ref->key[k];
            if (getenv("GN_TEST_VERBOSE"))
                fprintf(stderr, "%s: bucket %lld: %lld of %lld\n", name, ref->key[k],
                        bucket_of(got, ref->key[k]), ref->n[k]);
        }
    if (nlow >= 0)
        CHECK_MSG(low == nlow, "%s: %d tracks short of the clean run, %d expected", name, low,
                  nlow);
    else /* -1: at most one */
        CHECK_MSG(low <= 1, "%s: %d tracks short of the clean run, at most 1 expected", name, low);
    return which;
}

/* The quick plan with its on_fault object replaced (and, when drift is asked to fail, a
 * monitor drift limit of 0.3 %). */
static char *plan_with(const char *on_fault)
{
    size_t len = 0;
    char *plan = slurp_file(GN_SOURCE_DIR "/etc/plans/quick.json", &len);
    char *md = strstr(plan, "\"monitor_drift\": 0.02");
    if (md && strstr(on_fault, "\"drift\": \"fail\"")) {
        size_t at = (size_t)(md - plan), n = strlen("\"monitor_drift\": 0.02");
        char *p2 = malloc(len + 8);
        sprintf(p2, "%.*s\"monitor_drift\": 0.003%s", (int)at, plan, plan + at + n);
        free(plan);
        plan = p2;
        len = strlen(plan);
    }
    char *of = strstr(plan, "\"on_fault\"");
    char *end = of ? strchr(of, '}') : NULL;
    char *text = malloc(len + strlen(on_fault) + 16);
    sprintf(text, "%.*s\"on_fault\": %s%s", (int)(of - plan), plan, on_fault, end + 1);
    free(plan);
    return text;
}

/* Run the plan on a simulator configured by ini_text; the final status in *st. */
static void run(const char *name, const char *ini_text, const char *on_fault, char *db,
                size_t dbn, gn_core_status *st)
{
    char ini[300];
    snprintf(ini, sizeof ini, "%s/%s.ini", tmp, name);
    snprintf(db, dbn, "%s/%s.db", tmp, name);
    FILE *f = fopen(ini, "w");
    fputs(ini_text, f);
    fclose(f);
    char *text = plan_with(on_fault);
    gn_err e;
    gn_err_clear(&e);
    gn_core_cfg cfg = {.db_path = db, .sim_config = ini, .clock_virtual = 1,
                       .commit_interval = 0.1, .suspend_retry_s = 20, .max_retries = 2};
    gn_core *c;
    if (gn_core_open(&c, &cfg, &e)) {
        CHECK_MSG(0, "%s: %s", name, e.msg);
        free(text);
        return;
    }
    long long runid;
    CHECK_MSG(gn_core_submit(c, text, strlen(text), NAN, &runid, &e) == 0, "%s: %s", name, e.msg);
    free(text);
    for (int k = 0; k < 6000; k++) {
        gn_core_status_get(c, st);
        if (!strcmp(st->state, GN_STATE_DONE) || !strcmp(st->state, GN_STATE_FAILED))
            break;
        nap(0.01);
    }
    gn_core_status_get(c, st);
    gn_core_close(c);
    CHECK(db_ok(db));
}

/* The kind of the program step that event `kind` names (its detail's "step"), from a
 * compilation of the same plan against the same instrument. */
static int step_kind(const char *db, const char *kind, const char *name, const char *on_fault)
{
    char sql[200], ini[300];
    snprintf(sql, sizeof sql, "SELECT json_extract(detail, '$.step') FROM event WHERE kind='%s'",
             kind);
    long long k = db_scalar(db, sql);
    snprintf(ini, sizeof ini, "%s/%s.ini", tmp, name);
    char *text = plan_with(on_fault);
    gn_err e;
    gn_err_clear(&e);
    gn_sim_config sc;
    gn_sim_config_default(&sc);
    gn_plan p;
    gn_program g;
    int kindv = -1;
    if (gn_sim_config_load(&sc, ini, NULL, NULL, &e) == 0 &&
        gn_plan_parse(&p, text, strlen(text), name, &e) == 0) {
        if (gn_plan_compile(&p, &sc.model, &g, &e) == 0) {
            if (k >= 0 && (size_t)k < g.nstep)
                kindv = g.step[k].kind;
            gn_program_free(&g);
        }
        gn_plan_free(&p);
    }
    free(text);
    CHECK_MSG(kindv >= 0, "%s: no step for the %s event (%lld): %s", name, kind, k, e.msg);
    return kindv;
}

static long long events(const char *db, const char *kind, const char *like)
{
    char sql[300];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM event WHERE kind='%s' AND detail LIKE '%s'",
             kind, like);
    return db_scalar(db, sql);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    const char *all_suspend =
        "{\"lamp\": \"suspend\", \"drift\": \"suspend\", \"saturation\": \"flag\", "
        "\"device\": \"suspend\"}";
    char db[300], ini[400];
    gn_core_status st;
    buckets ref, got;

    run("clean", quick_lamp, all_suspend, db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_DONE), "clean: %s (%s)", st.state, st.reason);
    load_buckets(db, &ref, "");
    CHECK(ref.used > 5);

    /* A device timeout once, inside a step of the head's azimuth axis. */
    snprintf(ini, sizeof ini,
             "%s[fault.1]\nkind = timeout\ndevice = det_axis1\nat = 30\nprob = 1\nonce = 1\n",
             quick_lamp);
    run("dev_fail", ini, "{\"device\": \"fail\"}", db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_FAILED) && strstr(st.reason, "det_axis1"),
              "device fail: %s (%s)", st.state, st.reason);
    CHECK(db_scalar(db, "SELECT count(*) FROM run_state WHERE state='failed'") == 1);
    CHECK(events(db, "device_fault", "%\"action\":\"fail\"%") == 1);

    run("dev_skip", ini, "{\"device\": \"skip\"}", db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_DONE) && !strcmp(st.reason, "all steps run, 1 skipped"),
              "device skip: %s (%s)", st.state, st.reason);
    CHECK(events(db, "step_skipped", "%") == 1);
    load_buckets(db, &got, "");
    int kind = step_kind(db, "step_skipped", "dev_skip", "{\"device\": \"skip\"}");
    compare("device skip", &ref, &got, kind == GN_STEP_TRACK ? 1 : 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample WHERE flags & 8") == 0);

    run("dev_flag", ini, "{\"device\": \"flag\"}", db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_DONE) && !strcmp(st.reason, "all steps measured"),
              "device flag: %s (%s)", st.state, st.reason);
    CHECK(events(db, "step_incomplete", "%\"action\":\"flag\"%") == 1);
    load_buckets(db, &got, "");
    kind = step_kind(db, "step_incomplete", "dev_flag", "{\"device\": \"flag\"}");
    /* A track cut short is short by what it missed; one whose fault came in the settle
     * after its last reading is complete. Nothing else may differ. */
    long long short_key = compare("device flag", &ref, &got, kind == GN_STEP_TRACK ? -1 : 0);
    /* The marked samples, if the step had measured any, are all of that one track. */
    buckets marked;
    load_buckets(db, &marked, "AND (x.flags & 8) != 0");
    CHECK(marked.used <= 1);
    if (marked.used == 1 && short_key >= 0)
        CHECK(marked.key[0] == short_key);
    if (marked.used == 1)
        CHECK(bucket_of(&ref, marked.key[0]) > 0);

    /* A dead lamp: skip and flag cannot skip the preparation that every step needs. */
    snprintf(ini, sizeof ini, "%s[fault.1]\nkind = lamp\ndevice = source\nat = 40\nprob = 1\n",
             quick_lamp);
    run("lamp_skip", ini, "{\"lamp\": \"skip\"}", db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_FAILED), "dead lamp, skip: %s (%s)", st.state, st.reason);
    CHECK(events(db, "lamp_fault", "%\"at\":\"prepare\"%") >= 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='state' AND to_state='suspended'") ==
          2); /* max_retries */
    run("lamp_flag", ini, "{\"lamp\": \"flag\"}", db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_FAILED), "dead lamp, flag: %s (%s)", st.state, st.reason);
    CHECK(events(db, "lamp_fault", "%\"at\":\"prepare\"%") >= 1);

    /* Saturation once, after a step, with skip. */
    snprintf(ini, sizeof ini,
             "%s[fault.1]\nkind = saturate\ndevice = detector\nat = 35\nprob = 1\nonce = 1\n",
             quick_lamp);
    run("sat_skip", ini, "{\"saturation\": \"skip\"}", db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_DONE) && !strcmp(st.reason, "all steps run, 1 skipped"),
              "saturation skip: %s (%s)", st.state, st.reason);
    load_buckets(db, &got, "");
    kind = step_kind(db, "step_skipped", "sat_skip", "{\"saturation\": \"skip\"}");
    /* A track or a reference (a clipped beam scan spoils the incident power). */
    CHECK(kind == GN_STEP_TRACK || kind == GN_STEP_REFERENCE);
    compare("saturation skip", &ref, &got, kind == GN_STEP_TRACK ? 1 : 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample WHERE flags & 1") == 0);

    /* A drifting lamp with a tight monitor limit, with fail. */
    snprintf(ini, sizeof ini, "%sdrift_per_h = -0.9\n", quick_lamp);
    run("drift_fail", ini, "{\"drift\": \"fail\"}", db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_FAILED) && strstr(st.reason, "drifted"),
              "drift fail: %s (%s)", st.state, st.reason);

    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (!getenv("GN_TEST_KEEP"))
        CHECK(system(cmd) == 0);
    return check_done("test_onfault");
}
