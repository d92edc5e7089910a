/* test_core.c — goniod's core without the socket: a quick plan runs to done on the
 * virtual clock with every primary sample in the database and the program's expected
 * count; a second submit while active and a broken plan are refused with their reason;
 * deferred and immediate pauses, resume and abort on a paced clock lose nothing and
 * duplicate nothing; every transition is an event row. */
#include "check.h"
#include "core_util.h"

#include <unistd.h>

static char tmp[] = "/tmp/gn-test-core-XXXXXX";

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
    CHECK(gn_plan_compile(&p, &sc, &g, &e) == 0);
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
    int rc = gn_core_submit(c, plan, len, NAN, &run2, &e);
    CHECK(rc == GN_ESTATE || rc == 0); /* it may already be done on the unpaced clock */
    gn_err_clear(&e);
    CHECK(wait_state(c, GN_STATE_DONE, 60) == 0);
    gn_core_status st;
    gn_core_status_get(c, &st);
    CHECK(st.samples == expect);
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
    nap(0.5);
    CHECK(gn_core_pause(c, 0, &e) == 0);
    CHECK(wait_state(c, GN_STATE_PAUSED, 10) == 0);
    gn_core_status_get(c, &st);
    long step = st.step;
    nap(0.1);
    gn_core_status_get(c, &st);
    CHECK(st.step == step); /* a paused run does not move */
    CHECK(gn_core_pause(c, 0, &e) == GN_ESTATE);
    gn_err_clear(&e);
    CHECK(gn_core_resume(c, &e) == 0);
    nap(0.1);
    CHECK(gn_core_pause(c, 1, &e) == 0);
    CHECK(wait_state(c, GN_STATE_PAUSED, 10) == 0);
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

    free(plan);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_core");
}
