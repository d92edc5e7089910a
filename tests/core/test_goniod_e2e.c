/* test_goniod_e2e.c — the real goniod and gonio binaries on the virtual clock: a plan
 * submitted over the socket runs to done, `gonio status --watch` follows it, and the
 * samples goniod stored equal, value for value, those of `gonio sim --plan` on the same
 * plan (same instrument, same seed). A broken plan is refused with its JSON path and the
 * daemon keeps serving; SIGTERM stops it cleanly. GN_E2E_PLAN picks the plan (quick.json
 * by default; the soak label runs the two-day one); GN_E2E_SAMPLES, when set, is the
 * primary sample count the plan must give (test_goniod_e2e_count: a plan counted by hand). */
#include "check.h"
#include "core_util.h"
#include "pabopto.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-e2e-XXXXXX";

static int sh(const char *fmt, const char *a, const char *b, const char *c)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, fmt, a, b, c);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

typedef struct cmp_ctx {
    gn_pab_reader *r;
    long long n, diff;
} cmp_ctx;

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    const char *plan = getenv("GN_E2E_PLAN");
    if (!plan)
        plan = GN_SOURCE_DIR "/etc/plans/quick.json";
    char sock[300], db[300], out[300], log[300];
    snprintf(sock, sizeof sock, "%s/g.sock", tmp);
    snprintf(db, sizeof db, "%s/g.db", tmp);
    snprintf(out, sizeof out, "%s/sim", tmp);
    snprintf(log, sizeof log, "%s/goniod.log", tmp);
    pid_t pid = fork();
    if (pid == 0) {
        freopen(log, "w", stderr);
        execl(GN_BINARY_DIR "/daemon/goniod", "goniod", "--socket", sock, "--db", db, "--clock",
              "virtual", (char *)NULL);
        _exit(127);
    }
    for (int k = 0; k < 200 && access(sock, F_OK) != 0; k++)
        nap(0.01);
    CHECK(access(sock, F_OK) == 0);

    /* A broken plan: refused with its JSON path, the daemon stays up. */
    char bad[300];
    snprintf(bad, sizeof bad, "%s/bad.json", tmp);
    FILE *f = fopen(bad, "w");
    fputs("{\"sample\":{\"name\":\"b\"},\"incident\":{\"list\":[[30,0]]},\"scan\":{\"peak_step\":0}}", f);
    fclose(f);
    CHECK(sh(GN_BINARY_DIR "/cli/gonio submit %s --socket %s 2>%s/err.txt", bad, sock, tmp) == 1);
    char err[600], errf[300];
    snprintf(errf, sizeof errf, "%s/err.txt", tmp);
    size_t el;
    char *et = slurp_file(errf, &el);
    CHECK_MSG(et && strstr(et, "$.scan.peak_step") != NULL, "%s", et ? et : "(none)");
    free(et);
    (void)err;

    CHECK(sh(GN_BINARY_DIR "/cli/gonio submit %s --socket %s >%s/run.txt", plan, sock, tmp) == 0);
    CHECK(sh("timeout 600 " GN_BINARY_DIR "/cli/gonio status --watch --socket %s >%s/watch.txt%s",
             sock, tmp, "") == 0);
    CHECK(sh(GN_BINARY_DIR "/cli/gonio status --json --socket %s >%s/status.json%s", sock, tmp,
             "") == 0);
    char stf[300];
    snprintf(stf, sizeof stf, "%s/status.json", tmp);
    char *status = slurp_file(stf, &el);
    CHECK(status && strstr(status, "\"state\":\"done\"") != NULL);
    free(status);
    kill(pid, SIGTERM);
    int ws = 0;
    waitpid(pid, &ws, 0);
    CHECK(WIFEXITED(ws) && WEXITSTATUS(ws) == 0);
    CHECK(access(sock, F_OK) != 0); /* the socket is gone after a clean stop */
    CHECK(db_ok(db));

    /* The same plan through `gonio sim --plan`: same samples, bit for bit. */
    CHECK(sh(GN_BINARY_DIR "/cli/gonio sim --plan %s --raw --out %s >/dev/null%s", plan, out, "") == 0);
    sqlite3 *d;
    CHECK(sqlite3_open_v2(db, &d, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK);
    sqlite3_stmt *ss, *xs;
    CHECK(sqlite3_prepare_v2(d, "SELECT id, theta_i, phi_i, hemisphere FROM stream WHERE "
                                "run_id=1 AND kind='primary' ORDER BY id", -1, &ss, NULL) == 0);
    CHECK(sqlite3_prepare_v2(d, "SELECT theta, phi, v0 FROM sample WHERE stream_id=? ORDER BY id",
                             -1, &xs, NULL) == 0);
    long long total = 0, mismatches = 0;
    int streams = 0;
    while (sqlite3_step(ss) == SQLITE_ROW) {
        char path[600], tn[40], pn[40];
        double ti = sqlite3_column_double(ss, 1), pi = sqlite3_column_double(ss, 2);
        if (ti == floor(ti))
            snprintf(tn, sizeof tn, "%02d", (int)ti);
        else
            gn_fmt_double(tn, sizeof tn, ti);
        if (pi == floor(pi))
            snprintf(pn, sizeof pn, "%03d", (int)pi);
        else
            gn_fmt_double(pn, sizeof pn, pi);
        snprintf(path, sizeof path, "%s/%s_%s_%s.txt", out, sqlite3_column_text(ss, 3), tn, pn);
        gn_err e;
        gn_err_clear(&e);
        gn_pab_reader *r;
        if (gn_pab_open(&r, path, &e)) {
            CHECK_MSG(0, "%s", e.msg);
            continue;
        }
        streams++;
        sqlite3_bind_int64(xs, 1, sqlite3_column_int64(ss, 0));
        gn_pab_sample s;
        int rr;
        while (sqlite3_step(xs) == SQLITE_ROW) {
            rr = gn_pab_next(r, &s, &e);
            if (rr != 1) {
                mismatches++;
                break;
            }
            if (s.theta != sqlite3_column_double(xs, 0) || s.phi != sqlite3_column_double(xs, 1) ||
                s.v[0] != sqlite3_column_double(xs, 2))
                mismatches++;
            total++;
        }
        if (gn_pab_next(r, &s, &e) != 0)
            mismatches++; /* the file has more */
        sqlite3_reset(xs);
        gn_pab_close(r);
    }
    sqlite3_finalize(xs);
    sqlite3_finalize(ss);
    sqlite3_close(d);
    fprintf(stderr, "test_goniod_e2e: %lld samples in %d streams compared, %lld mismatches\n",
            total, streams, mismatches);
    CHECK(streams > 0 && total > 0);
    CHECK(mismatches == 0);
    /* GN_E2E_SAMPLES: a count worked out by hand from the plan (test_plan_count.c) */
    const char *want = getenv("GN_E2E_SAMPLES");
    if (want)
        CHECK_MSG(total == atoll(want), "goniod stored %lld samples, %s counted by hand", total,
                  want);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_goniod_e2e");
}
