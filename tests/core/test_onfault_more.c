/* test_onfault_more.c — the on_fault actions test_onfault leaves out, through the core on
 * the virtual clock: a dead lamp with "lamp": "fail" fails the run at once (no suspension,
 * no retry) with the lamp's error as the reason and one lamp_fault event saying
 * action "fail"; a drifting lamp beyond a tight monitor limit with "drift": "flag" runs to
 * done, noting monitor_drift (and lamp_out_of_band) events, with every primary sample of the clean run there
 * (the oracle: the same plan on the same simulator without the limit). */
#include "check.h"
#include "core_util.h"

#include <math.h>

static char tmp[] = "/tmp/gn-test-onfault2-XXXXXX";

/* The quick plan with its on_fault object replaced and the monitor drift limit set. */
static char *plan_with(const char *on_fault, const char *drift)
{
    size_t len = 0;
    char *plan = slurp_file(GN_SOURCE_DIR "/etc/plans/quick.json", &len);
    if (!plan)
        return NULL;
    char *md = strstr(plan, "\"monitor_drift\": 0.02");
    char *p2 = malloc(len + 64);
    if (md)
        sprintf(p2, "%.*s\"monitor_drift\": %s%s", (int)(md - plan), plan, drift,
                md + strlen("\"monitor_drift\": 0.02"));
    else
        strcpy(p2, plan);
    free(plan);
    char *of = strstr(p2, "\"on_fault\"");
    char *end = of ? strchr(of, '}') : NULL;
    if (!end)
        return p2;
    char *text = malloc(strlen(p2) + strlen(on_fault) + 16);
    sprintf(text, "%.*s\"on_fault\": %s%s", (int)(of - p2), p2, on_fault, end + 1);
    free(p2);
    return text;
}

static void run(const char *name, const char *ini_text, const char *on_fault, const char *drift,
                char *db, size_t dbn, gn_core_status *st)
{
    char ini[300];
    snprintf(ini, sizeof ini, "%s/%s.ini", tmp, name);
    snprintf(db, dbn, "%s/%s.db", tmp, name);
    FILE *f = fopen(ini, "w");
    fputs(ini_text, f);
    fclose(f);
    char *text = plan_with(on_fault, drift);
    CHECK(text != NULL);
    gn_err e;
    gn_err_clear(&e);
    gn_core_cfg cfg = {.db_path = db, .sim_config = ini, .clock_virtual = 1,
                       .commit_interval = 0.1, .suspend_retry_s = 20, .max_retries = 2};
    gn_core *c;
    memset(st, 0, sizeof *st);
    if (!text || gn_core_open(&c, &cfg, &e)) {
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
}

static long long count(const char *db, const char *sql)
{
    return db_scalar(db, sql);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    char db[300], ini[400];
    gn_core_status st;
    const char *lamp = "[lamp]\nwarmup_tau = 2\n";

    /* A dead lamp, "fail": failed on the first fault, never suspended. */
    snprintf(ini, sizeof ini, "%s[fault.1]\nkind = lamp\ndevice = source\nat = 40\nprob = 1\n",
             lamp);
    run("lamp_fail", ini, "{\"lamp\": \"fail\"}", "0.02", db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_FAILED), "%s (%s)", st.state, st.reason);
    CHECK(count(db, "SELECT count(*) FROM event WHERE kind='lamp_fault'") == 1);
    CHECK(count(db, "SELECT count(*) FROM event WHERE kind='lamp_fault' AND "
                    "json_extract(detail,'$.action')='fail'") == 1);
    CHECK(count(db, "SELECT count(*) FROM event WHERE kind='state' AND to_state='suspended'") == 0);
    CHECK(count(db, "SELECT count(*) FROM run_state WHERE state='failed'") == 1);
    /* The reason is the lamp's own error, as the event recorded it. */
    {
        sqlite3 *d;
        sqlite3_stmt *q;
        char err[256] = "";
        if (sqlite3_open_v2(db, &d, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK &&
            sqlite3_prepare_v2(d, "SELECT json_extract(detail,'$.error') FROM event WHERE "
                                  "kind='lamp_fault'", -1, &q, NULL) == SQLITE_OK) {
            if (sqlite3_step(q) == SQLITE_ROW && sqlite3_column_text(q, 0))
                snprintf(err, sizeof err, "%s", (const char *)sqlite3_column_text(q, 0));
            sqlite3_finalize(q);
        }
        sqlite3_close(d);
        CHECK_MSG(err[0] && strncmp(st.reason, err, sizeof st.reason - 1) == 0, "'%s' vs '%s'",
                  st.reason, err);
    }

    /* A drifting lamp: the clean run (no limit to speak of), then the same with a 0.3 %
     * limit; both with "flag" for the lamp and the drift: done, noted, the same primary
     * samples. */
    snprintf(ini, sizeof ini, "%sdrift_per_h = -0.9\n", lamp);
    run("drift_clean", ini, "{\"lamp\": \"flag\", \"drift\": \"flag\"}", "1", db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_DONE), "%s (%s)", st.state, st.reason);
    long long clean = count(db, "SELECT count(*) FROM sample x JOIN stream s ON s.id=x.stream_id "
                                "WHERE s.kind='primary'");
    CHECK(count(db, "SELECT count(*) FROM event WHERE kind='monitor_drift'") == 0);
    /* The lamp falls out of its 5 % band as it drifts: noted, not suspended. */
    CHECK(count(db, "SELECT count(*) FROM event WHERE kind='lamp_out_of_band'") >= 1);
    CHECK(count(db, "SELECT count(*) FROM event WHERE kind='state' AND to_state='suspended'") == 0);
    run("drift_flag", ini, "{\"lamp\": \"flag\", \"drift\": \"flag\"}", "0.003", db, sizeof db, &st);
    CHECK_MSG(!strcmp(st.state, GN_STATE_DONE), "%s (%s)", st.state, st.reason);
    CHECK(count(db, "SELECT count(*) FROM event WHERE kind='monitor_drift'") >= 1);
    CHECK(count(db, "SELECT count(*) FROM event WHERE kind='monitor_drift' AND "
                    "json_extract(detail,'$.error') IS NULL") == 0);
    long long flagged = count(db, "SELECT count(*) FROM sample x JOIN stream s ON "
                                  "s.id=x.stream_id WHERE s.kind='primary'");
    CHECK_MSG(flagged == clean && clean > 0, "%lld primary samples, the clean run %lld", flagged,
              clean);
    CHECK(st.samples == clean);

    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_onfault_more");
}
