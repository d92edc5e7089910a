/* bench_ingest.c — sample ingest into the session store with durable commits at a fixed
 * interval, as goniod streams them: prints samples/s and the worst commit latency.
 * usage: bench_ingest [N=10000000] [interval_s=0.5] [db path (default: a temp file)] */
#include "store.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 10000000L;
    double interval = argc > 2 ? atof(argv[2]) : 0.5;
    char path[256];
    if (argc > 3)
        snprintf(path, sizeof path, "%s", argv[3]);
    else
        snprintf(path, sizeof path, "/tmp/gonio-bench-ingest-%ld.db", (long)getpid());
    unlink(path);
    gn_err e;
    gn_err_clear(&e);
    gn_store *s = NULL;
    gn_writer *w = NULL;
    int64_t run = 0, stream = 0;
    gn_run_new rn = {.origin = "sim", .sample_name = "bench", .state = "running"};
    gn_stream_new sn = {.kind = "primary", .theta_i = 30, .quantity = "raw", .unit = "[uA]",
                        .channels = 1, .hemisphere = 'r'};
    if (gn_store_open(&s, path, GN_STORE_RW, &e) || gn_store_begin(s, &e) ||
        gn_store_run_create(s, &rn, &run, &e))
        goto fail;
    sn.run = run;
    if (gn_store_stream_create(s, &sn, &stream, &e) || gn_store_commit(s, &e) ||
        gn_writer_open(&w, s, interval, &e))
        goto fail;

    gn_sample x;
    gn_sample_init(&x);
    x.stream = stream;
    x.gain = 3;
    x.integ = 1e-3;
    double t0 = gn_store_monotonic();
    for (long k = 0; k < n; k++) {
        /* What a 1 kHz on-the-fly scan produces: a track of constant θ, φ advancing. */
        x.t = (double)k * 1e-3;
        x.theta = 1.5 + 3.0 * (double)((k / 1800) % 30);
        x.phi = 0.2 * (double)(k % 1800);
        x.v[0] = 0.01 + 1e-4 * sin((double)k);
        x.ax[0] = 30;
        x.ax[1] = 0;
        x.ax[2] = x.theta;
        x.ax[3] = x.phi;
        x.monitor = 1.0 + 1e-5 * (double)(k % 97);
        if (gn_writer_put(w, &x, NULL, &e))
            goto fail;
    }
    if (gn_writer_commit(w, &e))
        goto fail;
    double dt = gn_store_monotonic() - t0;
    gn_writer_stats st;
    gn_writer_stats_get(w, &st);
    printf("bench_ingest: %ld samples in %.2f s = %.0f samples/s; %lld durable commits "
           "(interval %.2f s, synchronous=FULL, WAL); worst commit %.1f ms, mean %.1f ms\n",
           n, dt, (double)n / dt, (long long)st.commits, interval, 1e3 * st.worst_commit_s,
           st.commits ? 1e3 * st.total_commit_s / (double)st.commits : 0.0);
    gn_writer_close(w, &e);
    gn_store_close(s);
    if (argc <= 3)
        bench_remove_db(path);
    return 0;
fail:
    fprintf(stderr, "bench_ingest: %s\n", e.msg);
    gn_writer_close(w, NULL);
    gn_store_close(s);
    return 1;
}
