/* par.c — the fit's one parallel primitive: split [0, n) into contiguous slices and run
 * them on POSIX threads (the model evaluations over ~1 M samples are the whole cost);
 * plus the timing, memory and hashing helpers the stages share. */
#include "internal.h"

#include <pthread.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

typedef struct slice {
    gn_par_fn fn;
    void *ctx;
    int t, nt;
    size_t n, nchunk;
} slice;

/* Thread t takes chunks t, t + nt, t + 2nt, ...: interleaved, so that work concentrated in
 * one part of the index range (one side's samples) is still shared. */
static void *run_slice(void *arg)
{
    slice *s = arg;
    for (size_t c = (size_t)s->t; c < s->nchunk; c += (size_t)s->nt)
        s->fn(s->ctx, s->t, s->n * c / s->nchunk, s->n * (c + 1) / s->nchunk);
    return NULL;
}

void gn_par_for(int nthreads, size_t n, gn_par_fn fn, void *ctx)
{
    if (nthreads > 8)
        nthreads = 8;
    if (nthreads <= 1 || n < 2048) {
        fn(ctx, 0, 0, n);
        return;
    }
    slice sl[8];
    pthread_t th[8];
    int started[8] = {0};
    size_t nchunk = (size_t)nthreads * 16;
    for (int t = 0; t < nthreads; t++)
        sl[t] = (slice){fn, ctx, t, nthreads, n, nchunk};
    for (int t = 1; t < nthreads; t++)
        started[t] = pthread_create(&th[t], NULL, run_slice, &sl[t]) == 0;
    run_slice(&sl[0]);
    for (int t = 1; t < nthreads; t++) {
        if (started[t])
            pthread_join(th[t], NULL);
        else
            run_slice(&sl[t]); /* could not start a thread: do it here */
    }
}

int gn_par_cpus(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    if (n < 1)
        n = 1;
    if (n > 8)
        n = 8;
    return (int)n;
}

double gn_fit_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

long gn_fit_peak_rss_kb(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return -1;
    return ru.ru_maxrss;
}

double gn_hash_u01(uint64_t index, uint64_t seed)
{
    uint64_t z = index * 0x9E3779B97F4A7C15ull + seed * 0xD1B54A32D192ED03ull + 1;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}
