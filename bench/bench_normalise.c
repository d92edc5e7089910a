/* bench_normalise.c — normalisation throughput on a two-day-sized synthetic capture:
 * N raw primary samples (default 20 M, in streams of 162 000 — one incident direction and
 * hemisphere each, a 0.25° × 0.8° grid) spread over 48 h with the plan defaults' cadence
 * (a dark step at 7 gain ranges every hour, a beam-scan reference every 30 min, the
 * monitor every 10 s), written by the tests' capture writer (tests/post/capture.c).
 * Prints samples/s of gn_normalise end to end (read, compute, write, one commit; wall and
 * CPU time, the machine being shared), of its computation alone (gn_norm_cal_apply on
 * streams already in memory) and of reading the raw streams alone, all on one core, and
 * the peak RSS. Usage: bench_normalise [N=20000000] [DB=bench_normalise.db]; an existing
 * DB is reused (the capture is not rebuilt) and its earlier normalised rows replaced. */
#include "bench_util.h"
#include "capture.h"
#include "post.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

/* User + system CPU seconds of this process (the machine is shared: wall time is not). */
static double cpu_seconds(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
}

typedef struct arr {
    gn_sample *x;
    size_t n, cap;
} arr;

static int collect(void *ctx, const gn_sample *x)
{
    arr *a = ctx;
    if (a->n == a->cap) {
        a->cap = a->cap ? 2 * a->cap : 1 << 16;
        a->x = realloc(a->x, a->cap * sizeof *a->x);
        if (!a->x)
            return GN_ENOMEM;
    }
    a->x[a->n++] = *x;
    return 0;
}

typedef struct core_ctx {
    gn_store *s;
    const gn_norm_cal *c;
    arr a;
    double *p;
    double seconds, read_cpu;
    size_t n;
    int rc;
} core_ctx;

static int on_stream(void *ctx, const gn_stream_info *si)
{
    core_ctx *k = ctx;
    if (strcmp(si->kind, "primary") != 0 || si->normalised)
        return 0;
    gn_err e;
    gn_err_clear(&e);
    k->a.n = 0;
    double c0 = cpu_seconds();
    if ((k->rc = gn_store_samples(k->s, si->id, collect, &k->a, &e)))
        return k->rc;
    k->read_cpu += cpu_seconds() - c0;
    k->p = realloc(k->p, k->a.n * sizeof *k->p);
    int64_t miss = 0;
    int mg = -1;
    double t0 = gn_store_monotonic();
    k->rc = gn_norm_cal_apply(k->c, k->a.x, k->a.n, k->p, &miss, &mg, &e);
    k->seconds += gn_store_monotonic() - t0;
    k->n += k->a.n;
    return k->rc;
}

int main(int argc, char **argv)
{
    double N = argc > 1 ? atof(argv[1]) : 2e7;
    const char *db = argc > 2 ? argv[2] : "bench_normalise.db";
    const double per = 162000; /* 0.25° × 0.8° cells per stream */
    int nstreams = (int)ceil(N / per);
    int ninc = (nstreams + 1) / 2;
    double *ti = malloc((size_t)ninc * sizeof *ti);
    for (int k = 0; k < ninc; k++)
        ti[k] = ninc > 1 ? 84.0 * k / (ninc - 1) : 30;
    gn_walter_params p = cap_walter_params;
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    gn_walter_init(&m, &p, &e);
    cap_spec sp;
    cap_defaults(&sp);
    sp.model = &m;
    sp.n_inc = ninc;
    sp.theta_i = ti;
    sp.dtheta = 0.25;
    sp.dphi = 0.8;
    sp.run_seconds = 48 * 3600.0;
    sp.ref_every = 1800;
    sp.dark_every = 3600;
    sp.flag_frac = 1e-4;

    gn_store *s = NULL;
    int64_t run = 1;
    gn_run_info ri;
    int have = 0;
    if (gn_store_open(&s, db, GN_STORE_RDONLY, &e) == 0 && gn_store_run_get(s, 1, &ri, &e) == 0)
        have = 1;
    gn_store_close(s);
    s = NULL;
    double t0 = gn_store_monotonic();
    if (!have) {
        cap_out co;
        if (cap_build(db, &sp, &co)) {
            fprintf(stderr, "bench_normalise: cannot build the capture\n");
            return 1;
        }
        run = co.run;
        printf("capture: %zu primary samples in %d streams over %.1f h, written in %.1f s\n",
               co.primary, nstreams, co.T / 3600, gn_store_monotonic() - t0);
    } else {
        printf("capture: reusing %s (%lld samples in all streams)\n", db, (long long)ri.samples);
    }
    gn_err_clear(&e);
    gn_norm_report rep;
    double c0 = cpu_seconds();
    if (gn_normalise_path(db, run, &rep, &e)) {
        fprintf(stderr, "bench_normalise: %s\n", e.msg);
        return 1;
    }
    double cpu = cpu_seconds() - c0;
    printf("normalise end to end: %lld samples, %d streams, %d references, %d dark steps: "
           "%.2f s wall, %.2f s CPU: %.3g samples/s of wall, %.3g per CPU second (one "
           "thread)\n",
           (long long)rep.samples, rep.streams, rep.references, rep.darks, rep.seconds, cpu,
           rep.samples / rep.seconds, rep.samples / cpu);

    /* the computation alone, on streams read into memory first */
    core_ctx k = {0};
    gn_norm_cal *c = NULL;
    if (gn_store_open(&s, db, GN_STORE_RDONLY, &e) || gn_norm_cal_load(s, run, &c, &e)) {
        fprintf(stderr, "bench_normalise: %s\n", e.msg);
        return 1;
    }
    k.s = s;
    k.c = c;
    if (gn_store_streams(s, run, on_stream, &k, &e) || k.rc) {
        fprintf(stderr, "bench_normalise: %s\n", e.msg);
        return 1;
    }
    printf("normalise computation alone: %zu samples in %.3f s: %.3g samples/s (one core)\n", k.n,
           k.seconds, k.n / k.seconds);
    printf("reading the raw streams alone: %.2f s CPU: %.3g samples/s; so writing the "
           "normalised rows (and replacing the earlier ones) is the rest of the CPU time\n",
           k.read_cpu, k.n / k.read_cpu);
    gn_norm_cal_free(c);
    gn_store_close(s);
    free(k.a.x);
    free(k.p);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    printf("peak RSS %ld MB\n", ru.ru_maxrss / 1024);
    free(ti);
    return 0;
}
