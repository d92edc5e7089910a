/* klems_build.c — tabulate one component of any BSDF source (gn_bsdf_src) as a Klems
 * matrix: each (outgoing, incident) patch pair holds the mean of the source over r² × r²
 * stratified direction pairs (r × r strata per patch, midpoints, uniform in projected
 * solid angle like RADIANCE's fo_getvec), which is the projected-solid-angle average that
 * bsdf2klems estimates with random samples. Incident patches follow RADIANCE's
 * incident-vector conventions (front incident = (−x, −y, +z) of the front-exiting patch
 * vector, back incident = its negation), outgoing ones the exiting conventions, so the
 * reader (bxml_eval.c) finds each entry where it was put. Threads split the incident
 * patches; sums are carried in long double so a constant source is reproduced exactly. */
#include "internal.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct kb_job {
    const gn_bsdf_src *src;
    const gn_klems_basis *b;
    gn_part part;
    int r;     /* strata per patch side */
    double *m; /* n × n, m[o·n + i] */
    int next;  /* next incident patch to do (under mu) */
    pthread_mutex_t mu;
} kb_job;

/* Sample s of the r×r strata of patch k, front-exiting: u ∈ [0,1) runs over cos²θ
 * between the band edges, the second coordinate over φ ± half a patch. */
static void patch_point(const gn_klems_basis *b, int k, int r, int s, double v[3])
{
    int li = 0, kk = k;
    while (li < b->nbands && kk >= b->nphi[li])
        kk -= b->nphi[li++];
    double u = (s / r + 0.5) / r, w = (s % r + 0.5) / r;
    double c0 = cos(M_PI / 180.0 * b->theta_lo[li]), c1 = cos(M_PI / 180.0 * b->theta_hi[li]);
    double d = (1.0 - u) * c0 * c0 + u * c1 * c1;
    double z = sqrt(d), st = sqrt(1.0 - d);
    double azi = 2.0 * M_PI * (kk + w - 0.5) / b->nphi[li];
    v[0] = cos(azi) * st;
    v[1] = sin(azi) * st;
    v[2] = z;
}

/* Incident and outgoing vectors of part p from front-exiting patch points. */
static void to_incident(gn_part p, double v[3])
{
    v[0] = -v[0];
    v[1] = -v[1];
    if (p == GN_PART_RB || p == GN_PART_TB)
        v[2] = -v[2];
}

static void to_outgoing(gn_part p, double v[3])
{
    if (p == GN_PART_RB || p == GN_PART_TF)
        v[2] = -v[2];
}

static void *kb_worker(void *arg)
{
    kb_job *j = arg;
    const gn_klems_basis *b = j->b;
    int n = b->n, r = j->r, ns = r * r;
    long double *acc = malloc(sizeof *acc * (size_t)n);
    double *odirs = malloc(sizeof *odirs * 3 * (size_t)n * (size_t)ns);
    if (!acc || !odirs) {
        free(acc);
        free(odirs);
        return (void *)1;
    }
    for (int o = 0; o < n; o++)
        for (int s = 0; s < ns; s++) {
            double *v = odirs + 3 * ((size_t)o * ns + s);
            patch_point(b, o, r, s, v);
            to_outgoing(j->part, v);
        }
    for (;;) {
        pthread_mutex_lock(&j->mu);
        int i = j->next++;
        pthread_mutex_unlock(&j->mu);
        if (i >= n)
            break;
        for (int o = 0; o < n; o++)
            acc[o] = 0.0L;
        for (int si = 0; si < ns; si++) {
            double iv[3];
            patch_point(b, i, r, si, iv);
            to_incident(j->part, iv);
            void *sl = j->src->slice_new ? j->src->slice_new(j->src->ctx, iv) : NULL;
            for (int o = 0; o < n; o++)
                for (int s = 0; s < ns; s++) {
                    const double *ov = odirs + 3 * ((size_t)o * ns + s);
                    acc[o] += sl ? j->src->slice_eval(sl, ov) : j->src->eval(j->src->ctx, iv, ov);
                }
            if (sl && j->src->slice_free)
                j->src->slice_free(sl);
        }
        long double cnt = (long double)ns * (long double)ns;
        for (int o = 0; o < n; o++)
            j->m[(size_t)o * n + i] = (double)(acc[o] / cnt);
    }
    free(acc);
    free(odirs);
    return NULL;
}

int gn_klems_build(gn_klems *k, gn_part part, const gn_bsdf_src *src, const gn_klems_basis *b,
                   int nsamples, int nthreads, gn_err *e)
{
    if (!k || !src || !src->eval || !b || b->n <= 0 || b->nbands <= 0 ||
        b->nbands > GN_KLEMS_MAXBANDS || part < GN_PART_RF || part > GN_PART_TB)
        return gn_err_set(e, GN_EINVAL, "klems build: bad arguments");
    if (nsamples <= 0)
        nsamples = 256;
    int r = (int)lround(pow((double)nsamples, 0.25));
    if (r < 1)
        r = 1;
    if (nthreads <= 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        nthreads = c < 1 ? 1 : (c > 8 ? 8 : (int)c);
    }
    if (nthreads > b->n)
        nthreads = b->n;
    double *m = calloc((size_t)b->n * (size_t)b->n, sizeof *m);
    if (!m)
        return gn_err_set(e, GN_ENOMEM, "klems build: out of memory (%d patches)", b->n);
    kb_job job = {.src = src, .b = b, .part = part, .r = r, .m = m, .next = 0};
    pthread_mutex_init(&job.mu, NULL);
    pthread_t th[8];
    int started = 0;
    for (int t = 1; t < nthreads && t < 8; t++)
        if (pthread_create(&th[started], NULL, kb_worker, &job) == 0)
            started++;
    kb_worker(&job);
    for (int t = 0; t < started; t++)
        pthread_join(th[t], NULL);
    pthread_mutex_destroy(&job.mu);
    /* a worker that could not allocate took no patch; the others finish every patch */
    int fail = job.next < b->n;
    if (fail) {
        free(m);
        return gn_err_set(e, GN_ENOMEM, "klems build: out of memory");
    }
    gn_klems_free(k);
    k->in = *b;
    k->out = *b;
    k->m = m;
    return 0;
}
