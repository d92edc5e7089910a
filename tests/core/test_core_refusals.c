/* test_core_refusals.c — refusals and transitions of the core that the other core tests
 * leave out, each with its message: nothing to pause, resume or abort on a fresh core;
 * listing runs once the database file was deleted; a second asynchronous submission while the first
 * one's outcome is uncollected; the outcome then (the plan's own message, once); a
 * lock file that cannot be created; a pause while suspended (straight to paused, with
 * its reason, and the suspension's retry never comes); an abort while suspended; a second
 * abort of an aborted run. */
#include "check.h"
#include "core_msg.h"
#include "core_util.h"

#include <errno.h>
#include <math.h>
#include <poll.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-corerefuse-XXXXXX";

static gn_core *open_core(const char *db, const char *ini, double speed, double retry_s)
{
    gn_core_cfg cfg = {.db_path = db, .sim_config = ini, .clock_virtual = 1,
                       .clock_speed = speed, .commit_interval = 0.1,
                       .suspend_retry_s = retry_s, .max_retries = 2};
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
    char db[300], want[600];

    /* The lock file's directory does not exist. */
    snprintf(db, sizeof db, "%s/no/such/dir/s.db", tmp);
    gn_core_cfg bad = {.db_path = db, .clock_virtual = 1};
    gn_core *c = NULL;
    CHECK(gn_core_open(&c, &bad, &e) == GN_EIO && c == NULL);
    snprintf(want, sizeof want, "%s.lock: cannot create the lock file: %s", db, strerror(ENOENT));
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    gn_err_clear(&e);

    /* A fresh core has nothing to pause, resume or abort; and once its database file is
     * gone (deleted under it), listing runs says it cannot open it. */
    snprintf(db, sizeof db, "%s/fresh.db", tmp);
    c = open_core(db, NULL, 0, 10);
    CHECK(c != NULL);
    if (c) {
        CHECK(gn_core_pause(c, 1, &e) == GN_ESTATE);
        snprintf(want, sizeof want, GN_CORE_MSG_NO_PAUSE, GN_STATE_IDLE);
        CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
        gn_err_clear(&e);
        CHECK(gn_core_resume(c, &e) == GN_ESTATE);
        snprintf(want, sizeof want, GN_CORE_MSG_NO_RESUME, GN_STATE_IDLE);
        CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
        gn_err_clear(&e);
        CHECK(gn_core_abort(c, &e) == GN_ESTATE);
        snprintf(want, sizeof want, GN_CORE_MSG_NO_ABORT, GN_STATE_IDLE);
        CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
        gn_err_clear(&e);
        char side[400];
        CHECK(unlink(db) == 0);
        snprintf(side, sizeof side, "%s-wal", db);
        unlink(side);
        snprintf(side, sizeof side, "%s-shm", db);
        unlink(side);
        json_t *runs = (json_t *)1;
        CHECK(gn_core_runs_json(c, &runs, &e) == GN_EDB);
        snprintf(want, sizeof want, "%s: cannot open database: ", db);
        CHECK_MSG(strncmp(e.msg, want, strlen(want)) == 0, "%s", e.msg);
        gn_err_clear(&e);
        gn_core_close(c);
    }

    /* Asynchronous submission: a bad plan, its outcome left uncollected. */
    snprintf(db, sizeof db, "%s/a.db", tmp);
    c = open_core(db, NULL, 0, 10);
    CHECK(c != NULL);
    if (c) {
        const char *badplan = "{\"sample\":{\"name\":\"x\"},\"incident\":{\"list\":[[200,0]]}}";
        CHECK(gn_core_submit_start(c, badplan, strlen(badplan), NAN, &e) == 0);
        int rc = 0;
        long long run = -1;
        int got = 0;
        for (int k = 0; k < 2000 && !got; k++) { /* the worker is done when it says so */
            struct pollfd p = {.fd = gn_core_event_fd(c), .events = POLLIN};
            poll(&p, 1, 5);
            /* peek without collecting: a new submission says whether it is done */
            gn_err pe;
            gn_err_clear(&pe);
            int r = gn_core_submit_start(c, plan, len, NAN, &pe);
            if (r == GN_ESTATE && strcmp(pe.msg, "the last submission's outcome was not "
                                                 "collected") == 0)
                got = 1;
            else
                CHECK_MSG(r == GN_ESTATE &&
                              strcmp(pe.msg, "another plan is being compiled: one run at a time") == 0,
                          "%d %s", r, pe.msg);
        }
        CHECK(got == 1);
        CHECK(gn_core_submit_poll(c, &rc, &run, &e) == 1);
        CHECK(rc == GN_EFORMAT);
        CHECK_MSG(strcmp(e.msg, "plan: $.incident.list[0]: theta_i must be within 0-180") == 0, "%s",
                  e.msg);
        gn_err_clear(&e);
        CHECK(gn_core_submit_poll(c, &rc, &run, &e) == 0); /* collected once */
        gn_core_status st;
        gn_core_status_get(c, &st);
        CHECK(strcmp(st.state, GN_STATE_IDLE) == 0 && st.run == 0);
        gn_core_close(c);
    }
    CHECK(db_scalar(db, "SELECT count(*) FROM run") == 0);

    /* Suspended by a device fault (the retry a virtual million seconds away, 250 s of
     * wall time at 4000×), then paused: paused at once with its reason, then aborted,
     * and aborted only once. */
    char ini[300];
    snprintf(ini, sizeof ini, "%s/fault.ini", tmp);
    FILE *f = fopen(ini, "w");
    if (f) {
        fputs("[lamp]\nwarmup_tau = 2\n[fault.1]\nkind = timeout\ndevice = det_axis1\nat = 30\n"
              "prob = 1\nonce = 1\n",
              f);
        fclose(f);
    }
    snprintf(db, sizeof db, "%s/b.db", tmp);
    c = open_core(db, ini, 4000, 1e6);
    CHECK(c != NULL);
    if (c) {
        long long run = 0;
        CHECK(gn_core_submit(c, plan, len, NAN, &run, &e) == 0);
        CHECK(wait_state(c, GN_STATE_SUSPENDED, 30) == 0);
        CHECK(gn_core_pause(c, 0, &e) == 0);
        gn_core_status st;
        gn_core_status_get(c, &st);
        CHECK_MSG(strcmp(st.state, GN_STATE_PAUSED) == 0 &&
                      strcmp(st.reason, "paused while suspended") == 0,
                  "%s (%s)", st.state, st.reason);
        nap(0.05);
        gn_core_status_get(c, &st);
        CHECK(strcmp(st.state, GN_STATE_PAUSED) == 0); /* no retry comes */
        CHECK(gn_core_abort(c, &e) == 0);
        CHECK(wait_state(c, GN_STATE_ABORTED, 10) == 0);
        CHECK(gn_core_abort(c, &e) == GN_ESTATE); /* once only */
        snprintf(want, sizeof want, GN_CORE_MSG_NO_ABORT, GN_STATE_ABORTED);
        CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
        gn_err_clear(&e);
        CHECK(wait_state(c, GN_STATE_ABORTED, 10) == 0);
        gn_core_close(c);
    }
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='state' AND to_state='suspended'") == 1);
    /* Aborted while suspended: straight to aborted, the retry never comes. */
    snprintf(db, sizeof db, "%s/c.db", tmp);
    c = open_core(db, ini, 4000, 1e6);
    CHECK(c != NULL);
    if (c) {
        long long run = 0;
        CHECK(gn_core_submit(c, plan, len, NAN, &run, &e) == 0);
        CHECK(wait_state(c, GN_STATE_SUSPENDED, 30) == 0);
        CHECK(gn_core_abort(c, &e) == 0);
        CHECK(wait_state(c, GN_STATE_ABORTED, 10) == 0);
        gn_core_status st;
        gn_core_status_get(c, &st);
        CHECK_MSG(strcmp(st.reason, GN_CORE_WHY_ABORTED) == 0, "%s", st.reason);
        gn_core_close(c);
    }
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='state' AND from_state='suspended' "
                        "AND to_state='aborted'") == 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='state' AND to_state='running'") == 1);
    snprintf(db, sizeof db, "%s/b.db", tmp);
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='state' AND to_state='paused' AND "
                        "json_extract(detail,'$.reason')='paused while suspended'") == 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM run_state WHERE state='aborted'") == 1);

    free(plan);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_core_refusals");
}
