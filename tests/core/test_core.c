/* test_core.c — goniod's core without the socket: a quick plan runs to done on the
 * virtual clock with every primary sample in the database and the program's expected
 * count; a second submit while active, a broken plan and a plan with a fatal compile
 * problem are refused with the real core's messages (the formats of core_msg.h, which the
 * server tests' fake core uses too); deferred and immediate pauses, resume and abort on a
 * paced clock lose nothing and duplicate nothing; every transition is an event row and
 * carries the reason core_msg.h names (the count itself is checked by hand in
 * test_plan_count.c). */
#include "check.h"
#include "sim.h"
#include "core_msg.h"
#include "core_util.h"

#include <time.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-core-XXXXXX";

/* Parses, but the compiler finds it longer than its limit: a fatal plan problem. */
static const char over_long[] =
    "{\"sample\":{\"name\":\"x\"},\"incident\":{\"list\":[[30,0]]},"
    "\"limits\":{\"max_hours\":0.001}}";

static gn_core *open_core(const char *db, double speed)
{
    gn_core_cfg cfg = {.db_path = db, .clock_virtual = 1, .clock_speed = speed,
                       .commit_interval = 0.2, .suspend_retry_s = 10, .max_retries = 2};
    gn_err e;
    gn_err_clear(&e);
    gn_core *c = NULL;
    if (gn_core_open(&c, &cfg, &e))
        fprintf(stderr, "core open: %s\n", e.msg);
    return c;
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    size_t len = 0;
    char *plan = slurp_file(GN_SOURCE_DIR "/etc/plans/quick.json", &len);
    CHECK(plan != NULL);
    gn_err e;
    gn_err_clear(&e);

    /* The expected sample count, from the compiler. */
    gn_plan p;
    gn_program g;
    gn_sim_config sc;
    gn_sim_config_default(&sc);
    CHECK(gn_plan_parse(&p, plan, len, "quick.json", &e) == 0);
    CHECK(gn_plan_compile(&p, &sc.model, &g, &e) == 0);
    long long expect = g.samples;
    gn_program_free(&g);
    gn_plan_free(&p);

    /* Straight through. */
    char db[256];
    snprintf(db, sizeof db, "%s/a.db", tmp);
    gn_core *c = open_core(db, 0);
    CHECK(c != NULL);
    long long run = 0, run2;
    /* A bad plan is refused with its path (while idle: a busy core refuses any plan
     * before compiling it). */
    const char *bad = "{\"sample\":{\"name\":\"x\"},\"incident\":{\"list\":[[200,0]]}}";
    CHECK(gn_core_submit(c, bad, strlen(bad), NAN, &run2, &e) == GN_EFORMAT);
    CHECK_MSG(strstr(e.msg, "$.incident.list[0]") != NULL, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_core_submit(c, plan, len, NAN, &run, &e) == 0);
    CHECK(run == 1);
    CHECK(wait_state(c, GN_STATE_DONE, 60) == 0);
    gn_core_status st;
    gn_core_status_get(c, &st);
    CHECK(st.samples == expect);
    CHECK_MSG(strcmp(st.reason, GN_CORE_WHY_DONE) == 0, "%s", st.reason);
    gn_core_close(c);
    long long n = db_scalar(db, "SELECT count(*) FROM sample x JOIN stream s ON x.stream_id=s.id "
                                "WHERE s.run_id=1 AND s.kind='primary'");
    CHECK_MSG(n == expect, "%lld samples stored, %lld expected", n, expect);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample x JOIN stream s ON x.stream_id=s.id "
                        "WHERE s.run_id=1 AND s.kind='dark'") == 20 * 6 * 15);
    /* 15 darks of 20 reads at each of the 6 gain ranges (the quick plan, etc/sim.ini). */
    CHECK(db_scalar(db, "SELECT step FROM run_state WHERE run_id=1") == 92);
    /* The monitor's own time series: one value per step once the lamp is seen. */
    long long nmon = db_scalar(db, "SELECT count(*) FROM sample x JOIN stream s ON "
                                   "x.stream_id=s.id WHERE s.run_id=1 AND s.kind='monitor'");
    CHECK_MSG(nmon > 80 && nmon <= 92, "%lld monitor samples", nmon);
    CHECK(db_scalar(db, "SELECT count(*) FROM run_state WHERE run_id=1 AND state='done'") == 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE run_id=1 AND kind='state' AND "
                        "to_state='done'") == 1);
    CHECK(db_ok(db));

    /* Paced clock: pause (deferred), resume, pause (immediate), resume, to done. */
    snprintf(db, sizeof db, "%s/b.db", tmp);
    c = open_core(db, 4000);
    CHECK(gn_core_submit(c, plan, len, NAN, &run, &e) == 0);
    gn_core_status_get(c, &st);
    CHECK_MSG(strcmp(st.reason, GN_CORE_WHY_SUBMITTED) == 0, "%s", st.reason);
    nap(0.5);
    CHECK(gn_core_pause(c, 0, &e) == 0);
    CHECK(wait_state(c, GN_STATE_PAUSED, 10) == 0);
    gn_core_status_get(c, &st);
    CHECK_MSG(strcmp(st.reason, GN_CORE_WHY_PAUSED) == 0, "%s", st.reason);
    long step = st.step;
    nap(0.1);
    gn_core_status_get(c, &st);
    CHECK(st.step == step); /* a paused run does not move */
    CHECK(gn_core_pause(c, 0, &e) == GN_ESTATE);
    char want[GN_ERR_MSG_MAX];
    snprintf(want, sizeof want, GN_CORE_MSG_NO_PAUSE, GN_STATE_PAUSED);
    CHECK_MSG(strcmp(e.msg, want) == 0, "'%s' vs '%s'", e.msg, want);
    gn_err_clear(&e);
    CHECK(gn_core_resume(c, &e) == 0);
    gn_core_status_get(c, &st);
    CHECK_MSG(strcmp(st.reason, GN_CORE_WHY_RESUMED) == 0, "%s", st.reason);
    nap(0.1);
    CHECK(gn_core_pause(c, 1, &e) == 0);
    CHECK(wait_state(c, GN_STATE_PAUSED, 10) == 0);
    gn_core_status_get(c, &st);
    CHECK_MSG(strcmp(st.reason, GN_CORE_WHY_PAUSED_NOW) == 0, "%s", st.reason);
    CHECK(gn_core_resume(c, &e) == 0);
    CHECK(wait_state(c, GN_STATE_DONE, 60) == 0);
    gn_core_status_get(c, &st);
    CHECK(st.samples == expect);
    gn_core_close(c);
    n = db_scalar(db, "SELECT count(*) FROM sample x JOIN stream s ON x.stream_id=s.id "
                      "WHERE s.run_id=1 AND s.kind='primary'");
    CHECK_MSG(n == expect, "after pauses: %lld samples stored, %lld expected", n, expect);
    CHECK(db_scalar(db, "SELECT count(*) FROM (SELECT stream_id, t FROM sample GROUP BY "
                        "stream_id, t HAVING count(*) > 1)") == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample WHERE flags & 2") >= 1); /* after resume */
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='state' AND to_state='paused'") == 2);

    /* Abort. */
    snprintf(db, sizeof db, "%s/c.db", tmp);
    c = open_core(db, 4000);
    CHECK(gn_core_submit(c, plan, len, NAN, &run, &e) == 0);
    nap(0.3);
    CHECK(gn_core_abort(c, &e) == 0);
    CHECK(wait_state(c, GN_STATE_ABORTED, 10) == 0);
    CHECK(gn_core_resume(c, &e) == GN_ESTATE);
    gn_err_clear(&e);
    gn_core_close(c);
    CHECK(db_scalar(db, "SELECT count(*) FROM run_state WHERE state='aborted'") == 1);
    CHECK(db_ok(db));

    /* Refusals, with the messages the fake core of the server tests shares (core_msg.h).
     * The run waits for a start_at a day ahead, so it is active for certain: a second
     * submit is refused, and so is a plan with a fatal compile problem. */
    snprintf(db, sizeof db, "%s/d.db", tmp);
    c = open_core(db, 0);
    /* A plan with a fatal problem (while idle: a busy core refuses before compiling). */
    CHECK(gn_core_submit(c, over_long, strlen(over_long), NAN, &run2, &e) == GN_EINVAL);
    snprintf(want, sizeof want, GN_CORE_MSG_PLAN, "$.limits.max_hours", "");
    CHECK_MSG(strncmp(e.msg, want, strlen(want)) == 0, "'%s' vs '%s...'", e.msg, want);
    gn_err_clear(&e);
    CHECK(gn_core_submit(c, plan, len, (double)time(NULL) + 86400, &run, &e) == 0);
    gn_core_status_get(c, &st);
    CHECK_MSG(strcmp(st.reason, GN_CORE_WHY_WAITING) == 0, "%s", st.reason);
    run2 = -1;
    CHECK(gn_core_submit(c, plan, len, NAN, &run2, &e) == GN_ESTATE);
    snprintf(want, sizeof want, GN_CORE_MSG_BUSY, run, GN_STATE_RUNNING);
    CHECK_MSG(strcmp(e.msg, want) == 0, "'%s' vs '%s'", e.msg, want);
    CHECK(run2 == -1);
    gn_err_clear(&e);
    CHECK(gn_core_abort(c, &e) == 0);
    CHECK(wait_state(c, GN_STATE_ABORTED, 10) == 0);
    gn_core_status_get(c, &st);
    CHECK_MSG(strcmp(st.reason, GN_CORE_WHY_ABORTED) == 0, "%s", st.reason);
    CHECK(gn_core_abort(c, &e) == GN_ESTATE);
    snprintf(want, sizeof want, GN_CORE_MSG_NO_ABORT, GN_STATE_ABORTED);
    CHECK_MSG(strcmp(e.msg, want) == 0, "'%s' vs '%s'", e.msg, want);
    gn_err_clear(&e);
    CHECK(gn_core_resume(c, &e) == GN_ESTATE);
    snprintf(want, sizeof want, GN_CORE_MSG_NO_RESUME, GN_STATE_ABORTED);
    CHECK_MSG(strcmp(e.msg, want) == 0, "'%s' vs '%s'", e.msg, want);
    gn_err_clear(&e);
    gn_core_close(c);
    CHECK(db_scalar(db, "SELECT count(*) FROM run") == 1);

    free(plan);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_core");
}
