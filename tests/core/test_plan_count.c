/* test_plan_count.c — an oracle that does not come from the implementation: a small
 * hand-made plan whose primary sample count is worked out below from its geometry alone,
 * (tests/core/plan_count.json) run through goniod's core (plan compiler, sequencer, store
 * writer) on the virtual clock; the samples stored must be exactly that count, track by
 * track. test_goniod_e2e_count runs the same plan through the goniod binary and checks
 * the same total (GN_E2E_SAMPLES). test_core and
 * test_goniod_e2e take their expectations from the compiler and from `gonio sim --plan`;
 * this one would catch a compiler and executor that agree with each other but not with
 * the plan.
 *
 * The plan: normal incidence (θi = 0, φi = 0), reflection only, no peak patch, tracks of
 * constant θo at theta_first = 20° and then every track_step = 40° up to the grazing limit
 * max_theta_o = 85° (etc/sim.ini [reach]): θo = 20° and 60° (100° > 85°, so two tracks).
 * A track of constant θo is a circle of circumference 360°·sin θo (in degrees of arc);
 * waypoints are along_step = 1° of arc apart, m = ⌈360·sin θo / 1⌉ of them, one per
 * detector reading:
 *   θo = 20°: 360 × 0.342020 = 123.127 → m = 124
 *   θo = 60°: 360 × 0.866025 = 311.769 → m = 312
 * total 124 + 312 = 436 primary samples.
 * Why nothing is cut away: every waypoint is reachable — the shadow cone (6.5°) and the
 * source optics (±5° around the lamp) lie around the incident beam, which is ≥ 20° from
 * both circles; the head's lowest elevation is −θo ≥ −60°, far from the sample-support
 * column (below −80°); θo ≤ 85°. Why one reading per waypoint: at rate_hz = 10 the head
 * may move vmax / rate = 200°/s / 10 Hz = 20° per reading, and no head axis moves more
 * than cot 20° ≈ 2.75° per 1° of arc on these circles, so no track is slowed down
 * (samples per track = (m − 1) × dt × rate + 1 = m). Splitting a circle where the head
 * azimuth wraps does not change the count. */
#include "check.h"
#include "core_util.h"

int main(void)
{
    char tmp[] = "/tmp/gn-test-count-XXXXXX";
    if (!mkdtemp(tmp))
        return 1;
    char db[300];
    snprintf(db, sizeof db, "%s/c.db", tmp);
    gn_core_cfg cfg = {.db_path = db, .clock_virtual = 1, .clock_speed = 0,
                       .commit_interval = 0.2, .suspend_retry_s = 10, .max_retries = 2};
    gn_err e;
    gn_err_clear(&e);
    gn_core *c = NULL;
    CHECK_MSG(gn_core_open(&c, &cfg, &e) == 0, "%s", e.msg);
    if (!c)
        return check_done("test_plan_count");
    size_t len = 0;
    char *plan = slurp_file(GN_SOURCE_DIR "/tests/core/plan_count.json", &len);
    CHECK(plan != NULL);
    long long run = 0;
    CHECK_MSG(plan && gn_core_submit(c, plan, len, NAN, &run, &e) == 0, "%s", e.msg);
    free(plan);
    CHECK(wait_state(c, GN_STATE_DONE, 60) == 0);
    gn_core_close(c);

    const char *prim = "SELECT count(*) FROM sample x JOIN stream s ON x.stream_id=s.id "
                       "WHERE s.run_id=1 AND s.kind='primary'";
    long long n = db_scalar(db, prim);
    CHECK_MSG(n == 124 + 312, "%lld primary samples stored, 436 counted by hand", n);
    /* track by track: the stored output directions lie on the two circles */
    char q[512];
    const int theta[2] = {20, 60}, count[2] = {124, 312};
    for (int k = 0; k < 2; k++) {
        snprintf(q, sizeof q, "%s AND abs(x.theta - %d) < 0.5", prim, theta[k]);
        long long m = db_scalar(db, q);
        CHECK_MSG(m == count[k], "θo %d: %lld samples, %d counted by hand", theta[k], m,
                  count[k]);
    }
    CHECK(db_ok(db));
    snprintf(q, sizeof q, "rm -rf %s", tmp);
    CHECK(system(q) == 0);
    return check_done("test_plan_count");
}
