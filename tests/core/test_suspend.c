/* test_suspend.c — suspenders through the core on the virtual clock, each with an
 * injected condition from the simulator's config: a drifting lamp trips the monitor
 * drift limit (re-reference, re-measure, finish with every sample); a transient device
 * timeout and a saturating detector suspend and re-measure the step; a dead lamp fails
 * the run after its retries, in the safe state. Every trip is an event row. */
#include "check.h"
#include "sim.h"
#include "core_util.h"

#include <unistd.h>

static char tmp[] = "/tmp/gn-test-susp-XXXXXX";

/* Replace the first `from` in buf (capacity cap) by `to`. */
static void replace_once(char *buf, size_t cap, const char *from, const char *to)
{
    char *p = strstr(buf, from);
    size_t lf = strlen(from), lt = strlen(to), rest = p ? strlen(p + lf) : 0;
    if (!p || (size_t)(p - buf) + lt + rest + 1 > cap)
        return;
    memmove(p + lt, p + lf, rest + 1);
    memcpy(p, to, lt);
}

/* Run the quick plan (with extra plan text spliced in for limits/on_fault) against a
 * simulator config; returns the final state and fills *samples. */
static void run_case(const char *name, const char *ini_text, const char *limits,
                     const char *want_state, const char *want_event, long long *samples,
                     long long *expect)
{
    char ini[300], db[300];
    snprintf(ini, sizeof ini, "%s/%s.ini", tmp, name);
    snprintf(db, sizeof db, "%s/%s.db", tmp, name);
    FILE *f = fopen(ini, "w");
    fputs(ini_text, f);
    fclose(f);
    size_t len = 0;
    char *plan = slurp_file(GN_SOURCE_DIR "/etc/plans/quick.json", &len);
    /* Replace the plan's limits object with the case's. */
    char *lim = strstr(plan, "\"limits\"");
    char *end = lim ? strchr(lim, '}') : NULL;
    char text[8192];
    snprintf(text, sizeof text, "%.*s%s%s", (int)(lim - plan), plan, limits, end + 1);
    free(plan);
    if (strstr(name, "drift")) /* a short beam scan: the reference's mean monitor is recent */
        replace_once(text, sizeof text, "\"every_steps\": 4}",
                     "\"every_steps\": 4, \"scan_radius\": 2, \"scan_step\": 0.5}");
    if (strstr(name, "saturate")) /* this case wants the plan to suspend on saturation */
        replace_once(text, sizeof text, "\"saturation\": \"flag\"", "\"saturation\": \"suspend\"");

    gn_err e;
    gn_err_clear(&e);
    gn_sim_config sc;
    gn_sim_config_default(&sc);
    gn_plan p;
    gn_program g;
    CHECK(gn_sim_config_load(&sc, ini, NULL, NULL, &e) == 0);
    CHECK_MSG(gn_plan_parse(&p, text, strlen(text), name, &e) == 0, "%s", e.msg);
    CHECK(gn_plan_compile(&p, &sc.model, &g, &e) == 0);
    *expect = g.samples;
    gn_program_free(&g);
    gn_plan_free(&p);

    gn_core_cfg cfg = {.db_path = db, .sim_config = ini, .clock_virtual = 1, .commit_interval = 0.1,
                       .suspend_retry_s = 20, .max_retries = 3};
    gn_core *c;
    if (gn_core_open(&c, &cfg, &e)) {
        CHECK_MSG(0, "%s", e.msg);
        return;
    }
    long long run;
    CHECK_MSG(gn_core_submit(c, text, strlen(text), NAN, &run, &e) == 0, "%s", e.msg);
    for (int k = 0; k < 6000; k++) {
        gn_core_status st;
        gn_core_status_get(c, &st);
        if (!strcmp(st.state, GN_STATE_DONE) || !strcmp(st.state, GN_STATE_FAILED))
            break;
        nap(0.01);
    }
    gn_core_status st;
    gn_core_status_get(c, &st);
    CHECK_MSG(strcmp(st.state, want_state) == 0, "%s: state %s (%s), wanted %s", name, st.state,
              st.reason, want_state);
    gn_core_close(c);
    char sql[300];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM event WHERE kind='%s'", want_event);
    CHECK_MSG(db_scalar(db, sql) >= 1, "%s: no '%s' event", name, want_event);
    *samples = db_scalar(db, "SELECT count(*) FROM sample x JOIN stream s ON x.stream_id=s.id "
                             "WHERE s.kind='primary'");
    CHECK(db_scalar(db, "SELECT count(*) FROM (SELECT stream_id, t FROM sample GROUP BY "
                        "stream_id, t HAVING count(*) > 1)") == 0);
    CHECK(db_ok(db));
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    long long n, expect;
    const char *quick_lamp = "[lamp]\nwarmup_tau = 2\n";
    char ini[512];

    /* Drifting lamp: the monitor drifts 0.9 per hour; the plan allows 0.3 %. */
    snprintf(ini, sizeof ini, "%sdrift_per_h = -0.9\n", quick_lamp);
    run_case("drift", ini, "\"limits\": {\"lamp_band\": 0.9, \"monitor_drift\": 0.003}",
             GN_STATE_DONE, "monitor_drift", &n, &expect);
    CHECK_MSG(n == expect, "drift: %lld samples, %lld expected", n, expect);

    /* A transient timeout on the head's azimuth axis, once. */
    snprintf(ini, sizeof ini,
             "%s[fault.1]\nkind = timeout\ndevice = det_axis1\nat = 30\nprob = 1\nonce = 1\n",
             quick_lamp);
    run_case("timeout", ini, "\"limits\": {}", GN_STATE_DONE, "device_fault", &n, &expect);
    CHECK_MSG(n == expect, "timeout: %lld samples, %lld expected", n, expect);

    /* A saturating detector, once, with the plan saying suspend. */
    snprintf(ini, sizeof ini,
             "%s[fault.1]\nkind = saturate\ndevice = detector\nat = 35\nprob = 1\nonce = 1\n",
             quick_lamp);
    run_case("saturate", ini, "\"limits\": {}",
             GN_STATE_DONE, "saturation", &n, &expect);
    CHECK_MSG(n == expect, "saturate: %lld samples, %lld expected", n, expect);

    /* A dead lamp: suspended, retried, failed. */
    snprintf(ini, sizeof ini, "%s[fault.1]\nkind = lamp\ndevice = source\nat = 40\nprob = 1\n",
             quick_lamp);
    run_case("lamp", ini, "\"limits\": {}", GN_STATE_FAILED, "lamp_fault", &n, &expect);
    CHECK(n < expect);

    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_suspend");
}
