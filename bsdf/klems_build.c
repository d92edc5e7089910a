/* klems_build.c — tabulate one component of any BSDF source (gn_bsdf_src) as a Klems
 * matrix: each (outgoing, incident) patch pair holds the mean of the source over ri² × ro²
 * stratified direction pairs (ri × ri strata in the incident patch, ro × ro in the
 * outgoing one, midpoints, uniform in projected solid angle like RADIANCE's fo_getvec),
 * the projected-solid-angle average that bsdf2klems estimates with random samples. A
 * narrow specular peak sits at each incident point's mirror direction, so where it falls
 * among the outgoing points decides what the entry reads: with one lattice for both, on
 * an outgoing point every time (walter-iso's parameters: the file's R(75°) 0.712 with 4 × 4
 * points a patch on both sides, 0.262 with 8 × 8 incident × 16 × 16 outgoing); with 2 × 16,
 * midway every time (the 75–90° band's albedo 7 % low). ro is chosen so the
 * ri incident points fall at ri different places among the outgoing ones, evenly spread
 * (gn_klems_strata), and the outgoing lattice is the finer — a patch holds the whole of a
 * narrow lobe, whose integral over it decides the entry, while the incident position only
 * moves it. Incident patches follow RADIANCE's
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
    int ri, ro; /* strata per patch side: incident, outgoing */
    double *m;  /* n × n, m[o·n + i] */
    int next;   /* next incident patch to do (under mu) */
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
    int n = b->n, r = j->ri, ns = r * r, ro = j->ro, nso = ro * ro;
    long double *acc = malloc(sizeof *acc * (size_t)n);
    double *odirs = malloc(sizeof *odirs * 3 * (size_t)n * (size_t)nso);
    if (!acc || !odirs) {
        free(acc);
        free(odirs);
        return (void *)1;
    }
    for (int o = 0; o < n; o++)
        for (int s = 0; s < nso; s++) {
            double *v = odirs + 3 * ((size_t)o * nso + s);
            patch_point(b, o, ro, s, v);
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
                for (int s = 0; s < nso; s++) {
                    const double *ov = odirs + 3 * ((size_t)o * nso + s);
                    acc[o] += sl ? j->src->slice_eval(sl, ov) : j->src->eval(j->src->ctx, iv, ov);
                }
            if (sl && j->src->slice_free)
                j->src->slice_free(sl);
        }
        long double cnt = (long double)ns * (long double)nso;
        for (int o = 0; o < n; o++)
            j->m[(size_t)o * n + i] = (double)(acc[o] / cnt);
    }
    free(acc);
    free(odirs);
    return NULL;
}

/* Where incident point k of an ri-lattice falls in an ro-lattice, in units of 1/(2ri) of
 * the outgoing spacing: (ro·(2k + 1) − ri) mod 2ri — 0 on an outgoing point, ri midway. */
static int phase(int ri, int ro, int k)
{
    return (int)(((long)ro * (2 * k + 1) - ri) % (2L * ri));
}

/* 1 when the ri incident points fall at ri different phases of the outgoing lattice. */
static int phases_spread(int ri, int ro)
{
    unsigned char seen[64] = {0};
    for (int k = 0; k < ri; k++) {
        int p = phase(ri, ro, k);
        if (p < 0 || p >= 64 || seen[p]++)
            return 0;
    }
    return 1;
}

void gn_klems_strata(int nsamples, int *ri, int *ro)
{
    double n = nsamples > 0 ? nsamples : 1;
    int a = (int)lround(pow(n, 0.25) / (2 * M_SQRT2));
    a = a < 1 ? 1 : a > 31 ? 31 : a;
    int b0 = (int)lround(sqrt(n) / a), b = b0 < 1 ? 1 : b0;
    /* the nearest ro (b0, b0 + 1, b0 − 1, b0 + 2, …) whose phases spread */
    for (int d = 0; d < 4 * a + 4; d++) {
        int c = b0 + (d % 2 ? (d + 1) / 2 : -(d / 2));
        if (c >= 1 && phases_spread(a, c)) {
            b = c;
            break;
        }
    }
    *ri = a;
    *ro = b;
}

int gn_klems_build(gn_klems *k, gn_part part, const gn_bsdf_src *src, const gn_klems_basis *b,
                   int nsamples, int nthreads, gn_err *e)
{
    if (!k || !src || !src->eval || !b || b->n <= 0 || b->nbands <= 0 ||
        b->nbands > GN_KLEMS_MAXBANDS || part < GN_PART_RF || part > GN_PART_TB)
        return gn_err_set(e, GN_EINVAL, "klems build: bad arguments");
    if (nsamples <= 0)
        nsamples = GN_KLEMS_SAMPLES;
    int ri, ro;
    gn_klems_strata(nsamples, &ri, &ro);
    if (nthreads <= 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        nthreads = c < 1 ? 1 : (c > 8 ? 8 : (int)c);
    }
    if (nthreads > b->n)
        nthreads = b->n;
    double *m = calloc((size_t)b->n * (size_t)b->n, sizeof *m);
    if (!m)
        return gn_err_set(e, GN_ENOMEM, "klems build: out of memory (%d patches)", b->n);
    kb_job job = {.src = src, .b = b, .part = part, .ri = ri, .ro = ro, .m = m, .next = 0};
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
