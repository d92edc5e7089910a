/* test_crash.c — kill -9 at random points of a simulated run, then recover and resume,
 * over and over: after every kill integrity_check is ok and every sample a checkpoint
 * covered is still there at the end; the finished run holds exactly the samples of an
 * uninterrupted one with no duplicates. GN_CRASH_ROUNDS sets the number of kills (20 by
 * default; the soak label runs more); when a run finishes before they are all made, it is
 * checked and the kills go on in a new run. */
#include "check.h"
#include "sim.h"
#include "core_util.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-crash-XXXXXX";
static const char done_sql[] = "SELECT count(*) FROM run_state WHERE run_id=1 AND state='done'";

/* Child: open the core (recovering), submit or resume, run to done, exit 0. */
static void child(const char *db, const char *ini, const char *plan, size_t len)
{
    gn_core_cfg cfg = {.db_path = db,
                       .sim_config = ini,
                       .clock_virtual = 1,
                       .clock_speed = 60,
                       .commit_interval = 0.05,
                       .suspend_retry_s = 5,
                       .max_retries = 3};
    gn_err e;
    gn_err_clear(&e);
    gn_core *c;
    if (gn_core_open(&c, &cfg, &e)) {
        fprintf(stderr, "child: %s\n", e.msg);
        _exit(3);
    }
    gn_core_status st;
    gn_core_status_get(c, &st);
    long long run;
    if (st.run == 0) {
        if (gn_core_submit(c, plan, len, NAN, &run, &e))
            _exit(4);
    } else if (strcmp(st.state, GN_STATE_PAUSED) == 0) {
        if (strcmp(st.reason, "recovered") != 0)
            _exit(5);
        if (gn_core_resume(c, &e))
            _exit(6);
    } else if (strcmp(st.state, GN_STATE_DONE) == 0) {
        gn_core_close(c);
        _exit(0);
    }
    int rc = wait_state(c, GN_STATE_DONE, 600);
    gn_core_close(c);
    _exit(rc ? 7 : 0);
}

/* A finished run in db after nk kills: exactly the samples of an uninterrupted run, no
 * duplicates, every sample a checkpoint covered after kill k still there, a recovery
 * recorded when there was a kill, and the database intact. */
static void check_run(const char *db, long long expect, const long long *cover_l,
                      const long long *cover_n, int nk)
{
    long long n = db_scalar(db, "SELECT count(*) FROM sample x JOIN stream s ON x.stream_id=s.id "
                                "WHERE s.run_id=1 AND s.kind='primary'");
    CHECK_MSG(n == expect, "%s: %lld samples after %d kills, %lld in an uninterrupted run", db, n,
              nk, expect);
    CHECK(db_scalar(db, "SELECT count(*) FROM (SELECT stream_id, t FROM sample GROUP BY "
                        "stream_id, t HAVING count(*) > 1)") == 0);
    for (int k = 0; k < nk; k++) {
        char sql[200];
        snprintf(sql, sizeof sql, "SELECT count(*) FROM sample WHERE id <= %lld", cover_l[k]);
        CHECK_MSG(db_scalar(db, sql) == cover_n[k], "%s, kill %d: checkpointed samples lost", db,
                  k);
    }
    CHECK(db_scalar(db, "SELECT count(*) FROM run") == 1);
    if (nk > 0)
        CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='recovered'") >= 1);
    CHECK(db_ok(db));
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    const char *env = getenv("GN_CRASH_ROUNDS");
    int rounds = env ? atoi(env) : 20;
    size_t len = 0;
    char *quick = slurp_file(GN_SOURCE_DIR "/etc/plans/quick.json", &len);
    /* A short beam scan, so that each restart's preparation stays a small part of the
     * run and the kills land in the scanning, as the kill window below assumes. */
    const char *from = "\"every_steps\": 4}";
    const char *to = "\"every_steps\": 4, \"scan_radius\": 2, \"scan_step\": 0.5}";
    char *at = strstr(quick, from);
    char *plan = malloc(len + strlen(to) + 1);
    snprintf(plan, len + strlen(to) + 1, "%.*s%s%s", (int)(at - quick), quick, to,
             at + strlen(from));
    free(quick);
    len = strlen(plan);
    char db[256], ini[256];
    snprintf(db, sizeof db, "%s/s.db", tmp);
    snprintf(ini, sizeof ini, "%s/sim.ini", tmp);
    FILE *f = fopen(ini, "w");
    fputs("[lamp]\nwarmup_tau = 2\n", f); /* a quick lamp: the kills land in the scanning */
    fclose(f);

    gn_err e;
    gn_err_clear(&e);
    gn_plan p;
    gn_program g;
    gn_sim_config sc;
    gn_sim_config_default(&sc);
    CHECK(gn_sim_config_load(&sc, ini, NULL, NULL, &e) == 0);
    CHECK(gn_plan_parse(&p, plan, len, "quick.json", &e) == 0);
    CHECK(gn_plan_compile(&p, &sc.model, &g, &e) == 0);
    long long expect = g.samples;
    double dur = g.duration;
    gn_program_free(&g);
    gn_plan_free(&p);

    /* What checkpoints covered after each kill: (last_seq, samples with id <= last_seq). */
    long long *cover_l = calloc((size_t)rounds + 1, sizeof *cover_l);
    long long *cover_n = calloc((size_t)rounds + 1, sizeof *cover_n);
    unsigned rnd = 12345;
    int kills = 0, k0 = 0, runs = 0, finished = 0;
    /* The run takes about dur/60 s of wall time, and every restart first spends a
     * preparation (warm-up, homing, dark, beam scan) before it measures on: each round is
     * killed at a random time within the first quarter of that. How far a round gets
     * depends on the machine and its load, so the run may finish before all the kills are
     * made (alone here: after 108 of 200): then it is checked and the kills go on in a new
     * run in a new database, until there have been `rounds` of them and the last run has
     * finished. */
    for (int r = 0; r < 3 * rounds + 50 && !(finished && kills >= rounds); r++) {
        if (finished) { /* the next run, in a database of its own */
            snprintf(db, sizeof db, "%s/s%d.db", tmp, runs);
            finished = 0;
            k0 = kills;
        }
        pid_t pid = fork();
        if (pid == 0)
            child(db, ini, plan, len);
        int status = 0;
        if (kills < rounds) {
            rnd = rnd * 1103515245u + 12345u;
            double at = 0.02 + (double)(rnd >> 8) / 16777216.0 * (dur / 60.0) * 0.25;
            nap(at);
            if (waitpid(pid, &status, WNOHANG) == 0) {
                kill(pid, SIGKILL);
                waitpid(pid, &status, 0);
                CHECK(db_ok(db));
                cover_l[kills] = db_scalar(db, "SELECT last_seq FROM run_state WHERE run_id=1");
                char sql[200];
                snprintf(sql, sizeof sql, "SELECT count(*) FROM sample WHERE id <= %lld",
                         cover_l[kills]);
                cover_n[kills] = db_scalar(db, sql);
                kills++;
                /* killed after the run's end (before the child left): the run is finished,
                 * and a next child would submit a second one */
                finished = db_scalar(db, done_sql) == 1;
                if (finished) {
                    check_run(db, expect, cover_l + k0, cover_n + k0, kills - k0);
                    runs++;
                }
                continue;
            }
        } else {
            waitpid(pid, &status, 0);
        }
        CHECK_MSG(WIFEXITED(status) && WEXITSTATUS(status) == 0, "child status %d", status);
        finished = db_scalar(db, done_sql) == 1;
        if (finished) {
            check_run(db, expect, cover_l + k0, cover_n + k0, kills - k0);
            runs++;
        }
    }
    fprintf(stderr, "test_crash: %d kills, %d runs finished, the last finished %d\n", kills, runs,
            finished);
    CHECK(kills == rounds);
    CHECK(finished);
    free(cover_l);
    free(cover_n);
    free(plan);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_crash");
}
