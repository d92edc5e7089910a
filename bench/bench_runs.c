/* bench_runs.c — the RUNS listing on a session with one two-day-like run: N samples
 * spread over 56 primary streams plus dark, reference and monitor, appended as goniod
 * does (batched, durable commits). Prints the ingest rate (with the writer's counts),
 * the listing through gn_store_runs (maintained counts), the same listing counted over
 * the sample table as before (the old query), a stream's samples read before and after
 * gn_store_run_finish, and what gn_store_run_finish itself takes.
 * usage: bench_runs [N=2000000] [DB (default: temp)] */
#include "store.h"

#include "bench_util.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define NPRIMARY 56

static int count_run(void *ctx, const gn_run_info *ri)
{
    *(int64_t *)ctx += ri->samples;
    return 0;
}

static int count_sample(void *ctx, const gn_sample *x)
{
    (void)x;
    (*(int64_t *)ctx)++;
    return 0;
}

/* The listing query as it was before the maintained counts. */
static int64_t old_listing(gn_store *s)
{
    sqlite3_stmt *st;
    int64_t total = 0;
    if (sqlite3_prepare_v2(gn_store_db(s),
                           "SELECT r.id, (SELECT count(*) FROM sample x JOIN stream s ON "
                           "x.stream_id=s.id WHERE s.run_id=r.id) FROM run r ORDER BY r.id",
                           -1, &st, NULL) != SQLITE_OK)
        return -1;
    while (sqlite3_step(st) == SQLITE_ROW)
        total += sqlite3_column_int64(st, 1);
    sqlite3_finalize(st);
    return total;
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 2000000L;
    char path[256];
    if (argc > 2)
        snprintf(path, sizeof path, "%s", argv[2]);
    else
        snprintf(path, sizeof path, "/tmp/gonio-bench-runs-%ld.db", (long)getpid());
    bench_remove_db(path);
    gn_err e;
    gn_err_clear(&e);
    gn_store *s = NULL;
    gn_writer *w = NULL;
    int64_t run = 0, streams[NPRIMARY + 3];
    gn_run_new rn = {.origin = "goniod", .sample_name = "bench", .state = "running"};
    if (gn_store_open(&s, path, GN_STORE_RW, &e) || gn_store_begin(s, &e) ||
        gn_store_run_create(s, &rn, &run, &e))
        goto fail;
    for (int k = 0; k < NPRIMARY + 3; k++) {
        static const char *const extra[] = {"dark", "reference", "monitor"};
        gn_stream_new sn = {.run = run,
                            .kind = k < NPRIMARY ? "primary" : extra[k - NPRIMARY],
                            .theta_i = 3.0 * (k / 2),
                            .quantity = "raw",
                            .unit = "[uA]",
                            .channels = 1,
                            .hemisphere = k < NPRIMARY ? (k % 2 ? 't' : 'r') : 0};
        if (gn_store_stream_create(s, &sn, &streams[k], &e))
            goto fail;
    }
    if (gn_store_commit(s, &e) || gn_writer_open(&w, s, 0.5, &e))
        goto fail;
    gn_sample x;
    gn_sample_init(&x);
    x.gain = 3, x.integ = 0.05;
    double t0 = gn_store_monotonic();
    for (long k = 0; k < n; k++) {
        /* A scan's samples in a row; every 500th sample a monitor reading, every 5000th a
         * dark and a reference read in between. */
        int sc = (int)((k * NPRIMARY) / n);
        x.stream = k % 5000 == 1   ? streams[NPRIMARY]
                   : k % 5000 == 2 ? streams[NPRIMARY + 1]
                   : k % 500 == 3  ? streams[NPRIMARY + 2]
                                   : streams[sc];
        x.t = (double)k * 0.05;
        x.theta = 1.5 + 3.0 * (double)((k / 1800) % 30);
        x.phi = 0.2 * (double)(k % 1800);
        x.v[0] = 0.01;
        x.monitor = 1.0;
        if (gn_writer_put(w, &x, NULL, &e))
            goto fail;
    }
    if (gn_writer_close(w, &e))
        goto fail;
    w = NULL;
    double t1 = gn_store_monotonic();
    /* A few small runs beside it, as in a real session. */
    for (int r = 0; r < 3; r++) {
        int64_t id, st;
        gn_stream_new sn = {.kind = "primary",
                            .quantity = "BSDF",
                            .channels = 1,
                            .hemisphere = 'r',
                            .normalised = 1};
        if (gn_store_begin(s, &e) || gn_store_run_create(s, &rn, &id, &e))
            goto fail;
        sn.run = id;
        if (gn_store_stream_create(s, &sn, &st, &e) || gn_store_commit(s, &e))
            goto fail;
    }
    printf("bench_runs: %ld samples in %zu streams ingested at %.0f samples/s (counted by "
           "the writer)\n",
           n, (size_t)(NPRIMARY + 3), (double)n / (t1 - t0));

    int64_t total = 0, old_total, one = 0;
    double a = gn_store_monotonic();
    if (gn_store_runs(s, count_run, &total, &e))
        goto fail;
    double b = gn_store_monotonic();
    old_total = old_listing(s);
    double c = gn_store_monotonic();
    if (gn_store_samples(s, streams[NPRIMARY / 2], count_sample, &one, &e))
        goto fail;
    double d = gn_store_monotonic();
    printf("bench_runs: RUNS listing %.2f ms (maintained counts, %lld samples); the old "
           "counting query %.0f ms (%lld); one stream's %lld samples read in %.0f ms "
           "without the index\n",
           1e3 * (b - a), (long long)total, 1e3 * (c - b), (long long)old_total, (long long)one,
           1e3 * (d - c));
    if (gn_store_run_finish(s, run, &e))
        goto fail;
    double f = gn_store_monotonic();
    int64_t one2 = 0, total2 = 0;
    if (gn_store_samples(s, streams[NPRIMARY / 2], count_sample, &one2, &e))
        goto fail;
    double g = gn_store_monotonic();
    if (gn_store_runs(s, count_run, &total2, &e))
        goto fail;
    double h = gn_store_monotonic();
    old_total = old_listing(s);
    double k = gn_store_monotonic();
    printf("bench_runs: gn_store_run_finish (index, recount) %.0f ms; then one stream read "
           "in %.0f ms, RUNS listing %.2f ms, the old counting query %.0f ms\n",
           1e3 * (f - d), 1e3 * (g - f), 1e3 * (h - g), 1e3 * (k - h));
    gn_store_close(s);
    if (argc <= 2)
        bench_remove_db(path);
    return total == old_total && total2 == total && one == one2 ? 0 : 1;
fail:
    fprintf(stderr, "bench_runs: %s\n", e.msg);
    gn_writer_close(w, NULL);
    gn_store_close(s);
    return 1;
}
