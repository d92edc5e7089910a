/* test_safety.c — goniod's core on the simulator, the hardening that a two-day run needs:
 *  - one goniod per database: a second core on a database a live one holds is refused
 *    with a message naming it, and opens once the first has closed;
 *  - "done" is announced only once committed: at the STATE done event the database
 *    already holds every sample the plan's geometry gives and run_state says done;
 *  - abort of a paused run ends in the safe state (lamp at standby, shutter closed);
 *  - an immediate pause leaves the axes at rest and the shutter closed, and the resume
 *    measures on without a suspension;
 *  - a wedged axis (never reports its move done) hits the wait's deadline, is stopped,
 *    and the run suspends and recovers instead of hanging;
 *  - the sequencer's heartbeat goes stale while it is stuck inside a driver call, so the
 *    watchdog stops being fed, and is fresh again afterwards;
 *  - at start-up the instrument is in its safe state before the core returns (READY);
 *  - the run listing shows a run whose stored name is not UTF-8 instead of dropping it;
 *  - a write lock held by another connection for 8 s with a small writer queue suspends
 *    the run and it finishes with every sample once the lock is gone. */
#include "check.h"
#include "sim.h"
#include "core_int.h"
#include "core_util.h"

#include <pthread.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-safety-XXXXXX";
static char *quick;
static size_t quick_len;
static long long quick_samples;
static int last_standby; /* the lamp's STANDBY flag at the last lamp_and_shutter */

static gn_core *open_core(const char *name, const char *ini_text, double speed, size_t qcap,
                          char *db, size_t dbn, gn_err *e)
{
    char ini[300];
    snprintf(ini, sizeof ini, "%s/%s.ini", tmp, name);
    snprintf(db, dbn, "%s/%s.db", tmp, name);
    FILE *f = fopen(ini, "w");
    fputs(ini_text, f);
    fclose(f);
    gn_core_cfg cfg = {.db_path = db, .sim_config = ini, .clock_virtual = 1, .clock_speed = speed,
                       .commit_interval = 0.1, .suspend_retry_s = 20, .max_retries = 3,
                       .queue_cap = qcap};
    gn_core *c = NULL;
    if (gn_core_open(&c, &cfg, e))
        return NULL;
    return c;
}

static long long primaries(const char *db)
{
    return db_scalar(db, "SELECT count(*) FROM sample x JOIN stream s ON x.stream_id=s.id WHERE "
                         "s.kind='primary'");
}

/* The lamp's output now, whether it is at its standby setpoint, the shutter. */
static void lamp_and_shutter(gn_core *c, double *power, int *open)
{
    gn_err e;
    gn_err_clear(&e);
    gn_source_status st = {0, -1, 0};
    pthread_mutex_lock(&c->mu); /* the sequencer is idle; the lock orders us after it */
    CHECK(gn_source_status_get(&c->ins.source, &st, &e) == 0);
    CHECK(gn_shutter_state(&c->ins.shutter, open, &e) == 0);
    pthread_mutex_unlock(&c->mu);
    *power = st.power;
    last_standby = (st.flags & GN_SOURCE_STANDBY) != 0;
}

static int axes_moving(gn_core *c)
{
    int moving = 0;
    pthread_mutex_lock(&c->mu);
    for (int k = 0; k < GN_NAXES; k++) {
        gn_axis_status st;
        gn_err e;
        gn_err_clear(&e);
        CHECK(gn_axis_status_get(&c->ins.axis[k], &st, &e) == 0);
        moving |= (st.flags & GN_AXIS_MOVING) != 0;
    }
    pthread_mutex_unlock(&c->mu);
    return moving;
}

static void two_daemons(void)
{
    char db[300], db2[300];
    gn_err e;
    gn_err_clear(&e);
    gn_core *a = open_core("lock", "[lamp]\nwarmup_tau = 2\n", 0, 0, db, sizeof db, &e);
    CHECK_MSG(a != NULL, "%s", e.msg);
    gn_core *b = open_core("lock", "[lamp]\nwarmup_tau = 2\n", 0, 0, db2, sizeof db2, &e);
    CHECK(b == NULL);
    CHECK(e.code == GN_ESTATE);
    CHECK_MSG(strstr(e.msg, db) && strstr(e.msg, "another goniod") && strstr(e.msg, "pid"),
              "message: %s", e.msg);
    gn_core_close(b);
    gn_core_close(a);
    gn_err_clear(&e);
    b = open_core("lock", "[lamp]\nwarmup_tau = 2\n", 0, 0, db2, sizeof db2, &e);
    CHECK_MSG(b != NULL, "after the first closed: %s", e.msg);
    gn_core_close(b);
}

static void done_is_durable(void)
{
    char db[300];
    gn_err e;
    gn_err_clear(&e);
    gn_core *c = open_core("durable", "[lamp]\nwarmup_tau = 2\n", 0, 0, db, sizeof db, &e);
    CHECK_MSG(c != NULL, "%s", e.msg);
    if (!c)
        return;
    long long run;
    CHECK(gn_core_submit(c, quick, quick_len, NAN, &run, &e) == 0);
    int seen = 0;
    for (int k = 0; k < 20000 && !seen; k++) {
        json_t *ev;
        while (!seen && gn_core_next_event(c, &ev)) {
            const char *to = json_string_value(json_object_get(ev, "to"));
            if (to && strcmp(to, GN_STATE_DONE) == 0) {
                /* Read the database the moment "done" is announced. */
                long long n = primaries(db);
                CHECK_MSG(n == quick_samples, "at the done event: %lld of %lld samples", n,
                          quick_samples);
                CHECK(db_scalar(db, "SELECT count(*) FROM run_state WHERE state='done'") == 1);
                seen = 1;
            }
            json_decref(ev);
        }
        nap(0.001);
    }
    CHECK(seen);
    gn_core_status st;
    gn_core_status_get(c, &st);
    CHECK(strcmp(st.state, GN_STATE_DONE) == 0);
    CHECK(primaries(db) == quick_samples);
    gn_core_close(c);
    /* The run's end built the per-stream read index. */
    CHECK(db_scalar(db, "SELECT count(*) FROM sqlite_master WHERE name='sample_stream'") == 1);
}

static void abort_from_paused(void)
{
    char db[300];
    gn_err e;
    gn_err_clear(&e);
    gn_core *c = open_core("abort", "[lamp]\nwarmup_tau = 2\n", 20, 0, db, sizeof db, &e);
    CHECK_MSG(c != NULL, "%s", e.msg);
    if (!c)
        return;
    long long run;
    CHECK(gn_core_submit(c, quick, quick_len, NAN, &run, &e) == 0);
    nap(0.3);
    CHECK(gn_core_pause(c, 0, &e) == 0);
    CHECK(wait_state(c, GN_STATE_PAUSED, 20) == 0);
    double power;
    int open;
    lamp_and_shutter(c, &power, &open);
    CHECK_MSG(power > 0.9 && !last_standby, "paused: lamp at %g (kept warm)", power);
    CHECK(open == 0);
    CHECK(gn_core_abort(c, &e) == 0);
    CHECK(wait_state(c, GN_STATE_ABORTED, 20) == 0);
    lamp_and_shutter(c, &power, &open);
    CHECK_MSG(last_standby, "aborted: the lamp is not at standby (output %g)", power);
    CHECK(open == 0);
    CHECK(!axes_moving(c));
    gn_core_close(c);
    CHECK(db_scalar(db, "SELECT count(*) FROM run_state WHERE state='aborted'") == 1);
}

static void pause_immediate(void)
{
    char db[300];
    gn_err e;
    gn_err_clear(&e);
    gn_core *c = open_core("pausenow", "[lamp]\nwarmup_tau = 2\n", 60, 0, db, sizeof db, &e);
    CHECK_MSG(c != NULL, "%s", e.msg);
    if (!c)
        return;
    long long run;
    CHECK(gn_core_submit(c, quick, quick_len, NAN, &run, &e) == 0);
    int tries = 0;
    for (int k = 0; k < 3; k++) { /* interrupt a few steps, wherever they are */
        nap(0.3 + 0.2 * k);
        if (gn_core_pause(c, 1, &e)) {
            gn_err_clear(&e);
            break;
        }
        CHECK(wait_state(c, GN_STATE_PAUSED, 20) == 0);
        tries++;
        CHECK_MSG(!axes_moving(c), "paused (immediate) with an axis still moving");
        double power;
        int open;
        lamp_and_shutter(c, &power, &open);
        CHECK(open == 0);
        CHECK(gn_core_resume(c, &e) == 0);
    }
    CHECK(tries >= 1);
    CHECK(wait_state(c, GN_STATE_DONE, 120) == 0);
    gn_core_close(c);
    CHECK_MSG(primaries(db) == quick_samples, "%lld of %lld samples", primaries(db), quick_samples);
    CHECK_MSG(db_scalar(db, "SELECT count(*) FROM event WHERE kind='state' AND "
                            "to_state='suspended'") == 0,
              "a resume after an immediate pause suspended");
    CHECK(db_scalar(db, "SELECT count(*) FROM (SELECT stream_id, t FROM sample GROUP BY "
                        "stream_id, t HAVING count(*) > 1)") == 0);
}

static void wedged_axis(void)
{
    char db[300];
    gn_err e;
    gn_err_clear(&e);
    gn_core *c = open_core("wedge",
                           "[lamp]\nwarmup_tau = 2\n[fault.1]\nkind = wedge\ndevice = det_axis1\n"
                           "at = 30\nprob = 1\nonce = 1\n",
                           0, 0, db, sizeof db, &e);
    CHECK_MSG(c != NULL, "%s", e.msg);
    if (!c)
        return;
    long long run;
    CHECK(gn_core_submit(c, quick, quick_len, NAN, &run, &e) == 0);
    CHECK(wait_state(c, GN_STATE_DONE, 120) == 0);
    gn_core_close(c);
    CHECK_MSG(primaries(db) == quick_samples, "%lld of %lld samples", primaries(db), quick_samples);
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='device_fault' AND detail LIKE "
                        "'%det_axis1: still moving%deadline%'") == 1);
}

static void heartbeat(void)
{
    char db[300];
    gn_err e;
    gn_err_clear(&e);
    /* The detector's first operation (its configuration in the warm-up) times out: 1 s of
     * the clock, 5 s of wall time at this pace, inside the driver call. */
    gn_core *c = open_core("beat",
                           "[lamp]\nwarmup_tau = 2\n[fault.1]\nkind = timeout\ndevice = detector\n"
                           "at = 0\nprob = 1\nonce = 1\n",
                           0.2, 0, db, sizeof db, &e);
    CHECK_MSG(c != NULL, "%s", e.msg);
    if (!c)
        return;
    CHECK(gn_core_alive(c, 1.0) == 1); /* idle */
    long long run;
    CHECK(gn_core_submit(c, quick, quick_len, NAN, &run, &e) == 0);
    int stale = 0, fresh_after = 0;
    for (int k = 0; k < 1000 && !fresh_after; k++) {
        int alive = gn_core_alive(c, 1.0);
        if (!alive)
            stale = 1;
        else if (stale)
            fresh_after = 1;
        nap(0.01);
    }
    CHECK_MSG(stale, "the heartbeat never went stale while the sequencer was stuck");
    CHECK(fresh_after);
    CHECK(gn_core_abort(c, &e) == 0);
    CHECK(wait_state(c, GN_STATE_ABORTED, 30) == 0);
    gn_core_close(c);
}

static void safe_at_start(void)
{
    char db[300];
    gn_err e;
    gn_err_clear(&e);
    gn_core *c = open_core("start", "[lamp]\nwarmup_tau = 2\n", 0, 0, db, sizeof db, &e);
    CHECK_MSG(c != NULL, "%s", e.msg);
    if (!c)
        return;
    double power;
    int open;
    lamp_and_shutter(c, &power, &open);
    CHECK(open == 0);
    CHECK(!axes_moving(c));
    CHECK_MSG(last_standby || power == 0, "lamp at %g, not at standby, at start-up", power);
    gn_core_close(c);
}

static void locked_database(void)
{
    char db[300];
    gn_err e;
    gn_err_clear(&e);
    gn_core *c = open_core("busy", "[lamp]\nwarmup_tau = 2\n", 40, 512, db, sizeof db, &e);
    CHECK_MSG(c != NULL, "%s", e.msg);
    if (!c)
        return;
    long long run;
    CHECK(gn_core_submit(c, quick, quick_len, NAN, &run, &e) == 0);
    nap(0.5);
    /* Paused, the writer goes idle after its commit, so the other connection gets the
     * lock at once (a busy writer would win every race for it); then measure on. */
    CHECK(gn_core_pause(c, 0, &e) == 0);
    CHECK(wait_state(c, GN_STATE_PAUSED, 30) == 0);
    db_holder h = {db, 8.0, 0};
    pthread_t th;
    pthread_create(&th, NULL, db_hold_lock, &h);
    db_wait_locked(&h);
    CHECK(__atomic_load_n(&h.locked, __ATOMIC_ACQUIRE) == 1);
    CHECK(gn_core_resume(c, &e) == 0);
    CHECK(wait_state(c, GN_STATE_SUSPENDED, 30) == 0);
    gn_core_status st;
    gn_core_status_get(c, &st);
    CHECK_MSG(strstr(st.reason, "locked by another connection"), "reason: %s", st.reason);
    CHECK(wait_state(c, GN_STATE_DONE, 120) == 0);
    pthread_join(th, NULL);
    gn_core_close(c);
    CHECK_MSG(primaries(db) == quick_samples, "%lld of %lld samples", primaries(db), quick_samples);
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='state' AND to_state='running' AND "
                        "detail LIKE '%database writable again%'") >= 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM (SELECT stream_id, t FROM sample GROUP BY "
                        "stream_id, t HAVING count(*) > 1)") == 0);
    CHECK(db_ok(db));
}

/* A run whose stored name is not UTF-8 (written by an older gonio, or by hand) is listed,
 * with U+FFFD for the bad byte, not dropped. */
static void odd_bytes_listed(void)
{
    char db[300];
    gn_err e;
    gn_err_clear(&e);
    snprintf(db, sizeof db, "%s/odd.db", tmp);
    gn_store *s;
    CHECK(gn_store_open(&s, db, GN_STORE_RW, &e) == 0);
    gn_run_new rn = {.origin = "import", .sample_name = "ok", .state = "done"};
    int64_t id;
    CHECK(gn_store_run_create(s, &rn, &id, &e) == 0);
    CHECK(sqlite3_exec(gn_store_db(s), "UPDATE run SET sample_name = 'felt ' || x'ff' || ' grey'",
                       NULL, NULL, NULL) == SQLITE_OK);
    gn_store_close(s);
    gn_core *c = open_core("odd", "[lamp]\nwarmup_tau = 2\n", 0, 0, db, sizeof db, &e);
    CHECK_MSG(c != NULL, "%s", e.msg);
    if (!c)
        return;
    json_t *runs = NULL;
    CHECK(gn_core_runs_json(c, &runs, &e) == 0);
    CHECK(json_array_size(runs) == 1);
    const char *name = json_string_value(json_object_get(json_array_get(runs, 0), "sample_name"));
    CHECK_MSG(name && !strcmp(name, "felt \xef\xbf\xbd grey"), "listed as '%s'", name ? name : "");
    json_decref(runs);
    gn_core_close(c);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    char *q0 = slurp_file(GN_SOURCE_DIR "/etc/plans/quick.json", &quick_len);
    /* Fewer, shorter beam scans than the example: the paced cases stay a few seconds. */
    const char *from = "\"every_steps\": 4}";
    const char *to = "\"every_steps\": 30, \"scan_radius\": 2, \"scan_step\": 0.5}";
    char *at = strstr(q0, from);
    quick = malloc(quick_len + strlen(to) + 1);
    snprintf(quick, quick_len + strlen(to) + 1, "%.*s%s%s", (int)(at - q0), q0, to,
             at + strlen(from));
    free(q0);
    quick_len = strlen(quick);
    /* The baseline for losses and doubles: the compiled count, which a clean run of the
     * quick plan reproduces (test_core) and which every case here must reach again. */
    gn_err e;
    gn_err_clear(&e);
    gn_sim_config sc;
    gn_sim_config_default(&sc);
    gn_plan p;
    gn_program g;
    CHECK(gn_plan_parse(&p, quick, quick_len, "quick.json", &e) == 0);
    CHECK(gn_plan_compile(&p, &sc.model, &g, &e) == 0);
    quick_samples = g.samples;
    gn_program_free(&g);
    gn_plan_free(&p);

    struct {
        const char *name;
        void (*fn)(void);
    } cases[] = {{"two_daemons", two_daemons},       {"odd_bytes_listed", odd_bytes_listed},
                 {"safe_at_start", safe_at_start},   {"done_is_durable", done_is_durable},
                 {"abort_from_paused", abort_from_paused}, {"pause_immediate", pause_immediate},
                 {"wedged_axis", wedged_axis},       {"heartbeat", heartbeat},
                 {"locked_database", locked_database}};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        cases[k].fn();
        clock_gettime(CLOCK_MONOTONIC, &b);
        fprintf(stderr, "test_safety: %s %.1f s\n", cases[k].name,
                (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec));
    }

    free(quick);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_safety");
}
