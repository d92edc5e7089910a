/* test_wire_goniod.c — the quick plan through goniod's core with etc/goniod-wire.ini as
 * shipped: every device on a real driver (Modbus TCP and RTU axes, the SCPI lamp supply,
 * the shutter on a tty, the USB head over its tunnel, the monitor lock-in) against
 * `gonio sim --serve --config etc/sim-wire.ini --speed 10` as a separate process at its
 * fixed endpoints. Checked against the same plan on the sim backend (the same instrument
 * ini, a virtual clock): the number of primary samples within 1 % (timing across the wire
 * moves a track's first and last readings), the raw signal sum within 2 %, and the
 * transcript: every device in it, and every stored detector sample accounted for by a
 * recorded detector reading. */
#include "check.h"
#include "core/core_util.h"
#include "daemon.h"
#include "daemon_int.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

static char dir[] = "/tmp/gn-test-wire-XXXXXX";

/* Start `gonio sim --serve` and wait (up to 20 s) for its "serving" line. */
static pid_t serve_start(void)
{
    int fd[2];
    if (pipe(fd) != 0)
        return -1;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fd[1], 1);
    posix_spawn_file_actions_addclose(&fa, fd[0]);
    char *argv[] = {GN_BINARY_DIR "/cli/gonio", "sim",     "--serve", "--config",
                    "etc/sim-wire.ini",         "--speed", "10",      NULL};
    pid_t pid = -1;
    int rc = posix_spawn(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fd[1]);
    if (rc != 0) {
        close(fd[0]);
        return -1;
    }
    char buf[4096];
    size_t n = 0;
    int ready = 0;
    for (int k = 0; k < 200 && !ready; k++) {
        struct pollfd p = {fd[0], POLLIN, 0};
        if (poll(&p, 1, 100) > 0) {
            ssize_t got = read(fd[0], buf + n, sizeof buf - 1 - n);
            if (got <= 0)
                break;
            n += (size_t)got;
            buf[n] = 0;
            ready = strstr(buf, "serving at") != NULL;
        }
    }
    close(fd[0]);
    if (!ready) {
        fprintf(stderr, "gonio sim --serve did not come up: '%s'\n", buf);
        kill(pid, SIGKILL);
        waitpid(pid, NULL, 0);
        return -1;
    }
    return pid;
}

/* Run the quick plan on a core; the primary sample count, or -1. */
static long long measure(const gn_core_cfg *cfg, double timeout_s)
{
    gn_core *c = NULL;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_core_open(&c, cfg, &e) == 0, "%s", e.msg);
    if (!c)
        return -1;
    size_t plan_len = 0;
    char *plan = slurp_file("etc/plans/quick.json", &plan_len);
    long long run = 0;
    CHECK_MSG(plan && gn_core_submit(c, plan, strlen(plan), NAN, &run, &e) == 0, "%s", e.msg);
    free(plan);
    gn_core_status st;
    for (double t = 0; t < timeout_s; t += 0.01) {
        gn_core_status_get(c, &st);
        if (!strcmp(st.state, GN_STATE_DONE) || !strcmp(st.state, GN_STATE_FAILED) ||
            !strcmp(st.state, GN_STATE_ABORTED))
            break;
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    CHECK_MSG(!strcmp(st.state, GN_STATE_DONE), "state %s (%s), last event %s", st.state, st.reason,
              st.last_event);
    gn_core_close(c);
    return st.samples;
}

static double scalar(const char *db, const char *sql)
{
    sqlite3 *h = NULL;
    double v = NAN;
    if (sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK) {
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(h, sql, -1, &st, NULL) == SQLITE_OK &&
            sqlite3_step(st) == SQLITE_ROW)
            v = sqlite3_column_double(st, 0);
        else
            fprintf(stderr, "%s: %s\n", sql, sqlite3_errmsg(h));
        sqlite3_finalize(st);
    }
    sqlite3_close(h);
    return v;
}

int main(void)
{
    CHECK(mkdtemp(dir) != NULL);
    CHECK(chdir(GN_SOURCE_DIR) == 0); /* the ini's relative paths, as a user runs it */
    char dbw[256], dbs[256];
    snprintf(dbw, sizeof dbw, "%s/wire.db", dir);
    snprintf(dbs, sizeof dbs, "%s/sim.db", dir);

    gn_goniod_cfg gc;
    gn_goniod_cfg_default(&gc);
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_goniod_cfg_load(&gc, "etc/goniod-wire.ini", &e) == 0, "%s", e.msg);
    gn_dev_config dev[GN_INSTR_NDEVICES];
    gn_goniod_cfg_devices(&gc, dev);
    for (int k = 0; k < GN_INSTR_NDEVICES; k++)
        CHECK_MSG(strncmp(dev[k].driver, "sim-", 4) != 0, "%s uses %s", dev[k].name, dev[k].driver);

    pid_t srv = serve_start();
    CHECK(srv > 0);
    long long nw = -1;
    if (srv > 0) {
        gn_core_cfg wc = {.db_path = dbw,
                          .sim_config = gc.sim_config,
                          .devices = dev,
                          .ndevices = GN_INSTR_NDEVICES,
                          .record = gc.record,
                          .track_lead = gc.track_lead,
                          .clock_virtual = gc.clock_virtual,
                          .clock_speed = gc.speed,
                          .commit_interval = gc.commit_interval,
                          .suspend_retry_s = gc.suspend_retry_s,
                          .max_retries = gc.max_retries};
        nw = measure(&wc, 400);
        kill(srv, SIGINT);
        int st = 0;
        waitpid(srv, &st, 0);
        CHECK_MSG(WIFEXITED(st) && WEXITSTATUS(st) == 0, "gonio sim --serve exit status %d", st);
    }
    gn_core_cfg sc = {.db_path = dbs,
                      .sim_config = gc.sim_config,
                      .clock_virtual = 1,
                      .commit_interval = 0.5,
                      .suspend_retry_s = 30,
                      .max_retries = 3};
    long long ns = measure(&sc, 120);
    printf("primary samples: %lld through the wire, %lld on the sim backend\n", nw, ns);
    CHECK(ns > 1000);
    CHECK_MSG(fabs((double)(nw - ns)) <= 0.01 * (double)ns, "%lld vs %lld", nw, ns);

    const char *sum = "SELECT sum(v0) FROM sample JOIN stream s ON s.id = stream_id "
                      "WHERE s.kind = 'primary'";
    double sw = scalar(dbw, sum), ss = scalar(dbs, sum);
    printf("raw signal sum: %.6g through the wire, %.6g on the sim backend\n", sw, ss);
    CHECK_MSG(fabs(sw / ss - 1) < 0.02, "%g vs %g", sw, ss);

    /* The transcript: every device, and every detector sample from a recorded reading. */
    double ndev = scalar(dbw, "SELECT count(DISTINCT device) FROM transcript WHERE run_id = 1");
    CHECK_MSG(ndev == 8, "%g devices in the transcript", ndev);
    double readings =
        scalar(dbw, "SELECT coalesce(sum(json_array_length(response, '$.readings')), 0)"
                    " FROM transcript WHERE device = 'detector' AND op = 'stream_read'"
                    " AND rc = 0") +
        scalar(dbw, "SELECT count(*) FROM transcript WHERE device = 'detector' AND "
                    "op = 'read' AND rc = 0");
    double stored = scalar(dbw, "SELECT count(*) FROM sample JOIN stream s ON s.id = stream_id "
                                "WHERE s.kind IN ('primary', 'dark', 'reference')");
    printf("detector readings recorded %.0f, detector samples stored %.0f\n", readings, stored);
    CHECK(stored > 1000 && readings >= stored);
    double tracks = scalar(dbw, "SELECT count(*) FROM transcript WHERE device = 'det_axis1' AND "
                                "op = 'move_profile' AND rc = 0");
    double starts = scalar(dbw, "SELECT count(*) FROM transcript WHERE device = 'detector' AND "
                                "op = 'stream_start' AND rc = 0");
    /* one stream start per track profile, but for a track retried after an exchange failed
     * between its profile and its start (under load the USB tunnel can time out once: the
     * retry moves the profile again) — each such retry left a failed exchange behind */
    double failed = scalar(dbw, "SELECT count(*) FROM transcript WHERE run_id = 1 AND rc != 0");
    CHECK_MSG(starts >= 60 && tracks >= starts && tracks - starts <= failed,
              "%g profiles, %g stream starts, %g failed exchanges", tracks, starts, failed);

    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", dir);
    return check_done("test_wire_goniod");
}
