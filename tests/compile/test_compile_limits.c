/* test_compile_limits.c — oversized plans are refused before the expensive work, with a
 * fatal problem naming the JSON path: 6000 incident directions ($.incident), scans whose
 * waypoints would take more memory than the limit ($.scan), and tracks beyond the step
 * limit ($.scan, stopped after the first chunk of scans past it). goniod's submit refuses
 * them with "plan: PATH: what". The example two-day plans fit (test_compile_ref). */
#include "check.h"
#include "daemon.h"
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A plan text with n incident directions (θ 0–80, φ stepping) and the given scan object. */
static char *plan_text(int n, const char *scan, const char *hemis)
{
    size_t cap = 256 + (size_t)n * 24 + strlen(scan);
    char *t = malloc(cap);
    size_t k = (size_t)snprintf(t, cap,
                                "{\"sample\":{\"name\":\"big\",\"symmetry\":\"anisotropic\"},"
                                "\"hemispheres\":%s,\"scan\":%s,\"incident\":{\"list\":[",
                                hemis, scan);
    for (int j = 0; j < n; j++)
        k += (size_t)snprintf(t + k, cap - k, "%s[%d,%g]", j ? "," : "", j % 81,
                              (j / 81) * 4.5); /* all distinct: plans refuse repeats */
    snprintf(t + k, cap - k, "]}}");
    return t;
}

/* Compile text; returns the first fatal problem as "PATH: what" in buf ("" if none). */
static void compile_text(const char *text, char *buf, size_t n, double *secs)
{
    gn_sim_config sc;
    gn_sim_config_default(&sc);
    gn_plan p;
    gn_program g;
    gn_err e;
    gn_err_clear(&e);
    buf[0] = 0;
    double t0 = now();
    int rc = gn_plan_parse(&p, text, strlen(text), "big.json", &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return;
    rc = gn_plan_compile(&p, &sc.model, &g, &e);
    *secs = now() - t0;
    CHECK_MSG(rc == 0, "%s", e.msg);
    for (size_t k = 0; !rc && k < g.nproblem; k++)
        if (g.problem[k].fatal) {
            snprintf(buf, n, "%s: %s", g.problem[k].path, g.problem[k].what);
            break;
        }
    if (!rc)
        gn_program_free(&g);
    gn_plan_free(&p);
}

int main(void)
{
    char msg[400], want[200];
    double secs = 0;

    /* Directions: refused at once, before a single scan is built. */
    char *t = plan_text(6000, "{\"track_step\":10,\"along_step\":2,\"peak\":false}", "[\"r\"]");
    compile_text(t, msg, sizeof msg, &secs);
    snprintf(want, sizeof want, "$.incident: 6000 directions, limit %d", GN_PLAN_MAX_DIRECTIONS);
    CHECK_MSG(strcmp(msg, want) == 0, "got \"%s\"", msg);
    fprintf(stderr, "directions limit: refused in %.3f s\n", secs); /* a figure, not a test */

    /* ... and goniod's submit says so, naming the path. */
    char tmp[] = "/tmp/gn-test-limits-XXXXXX", db[128];
    CHECK(mkdtemp(tmp) != NULL);
    snprintf(db, sizeof db, "%s/s.db", tmp);
    gn_core_cfg cfg = {.db_path = db,
                       .clock_virtual = 1,
                       .commit_interval = 0.2,
                       .suspend_retry_s = 10,
                       .max_retries = 2};
    gn_err e;
    gn_err_clear(&e);
    gn_core *c = NULL;
    CHECK(gn_core_open(&c, &cfg, &e) == 0);
    long long run = 0;
    if (c) {
        CHECK(gn_core_submit(c, t, strlen(t), NAN, &run, &e) == GN_EINVAL);
        snprintf(want, sizeof want, "plan: $.incident: 6000 directions, limit %d",
                 GN_PLAN_MAX_DIRECTIONS);
        CHECK_MSG(strcmp(e.msg, want) == 0, "got \"%s\"", e.msg);
        gn_core_close(c);
    }
    free(t);
    char side[160];
    unlink(db);
    snprintf(side, sizeof side, "%s-wal", db), unlink(side);
    snprintf(side, sizeof side, "%s-shm", db), unlink(side);
    rmdir(tmp);

    /* At the limit is fine: 1000 coarse directions compile. */
    t = plan_text(GN_PLAN_MAX_DIRECTIONS, "{\"track_step\":30,\"along_step\":30,\"peak\":false}",
                  "[\"r\"]");
    compile_text(t, msg, sizeof msg, &secs);
    CHECK_MSG(strstr(msg, "directions") == NULL, "got \"%s\"", msg);
    free(t);

    /* Bytes: 200 directions of a 0.05° scan, ~0.4 M candidates each: refused at once. */
    t = plan_text(200, "{\"track_step\":1,\"along_step\":0.05,\"peak\":true}", "[\"r\",\"t\"]");
    compile_text(t, msg, sizeof msg, &secs);
    CHECK_MSG(strncmp(msg, "$.scan: ", 8) == 0 && strstr(msg, "MiB of waypoints, limit 512 MiB"),
              "got \"%s\"", msg);
    fprintf(stderr, "bytes limit: refused in %.3f s\n", secs); /* a figure, not a test */
    free(t);

    /* Steps: 0.1° between tracks, few points on each: ~850 tracks a scan, 1000 scans. The
     * compile stops after the chunk of scans that passes the limit. */
    t = plan_text(500, "{\"track_step\":0.1,\"along_step\":30,\"peak\":false}", "[\"r\",\"t\"]");
    compile_text(t, msg, sizeof msg, &secs);
    snprintf(want, sizeof want, "limit %d", GN_PLAN_MAX_STEPS);
    CHECK_MSG(strncmp(msg, "$.scan: more than ", 18) == 0 && strstr(msg, want) &&
                  strstr(msg, "tracks of the first"),
              "got \"%s\"", msg);
    fprintf(stderr, "steps limit: %s (%.2f s)\n", msg, secs);
    free(t);
    return check_done("test_compile_limits");
}
