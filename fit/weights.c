/* weights.c — solid-angle weights for irregular samples (DESIGN.md §7): dense zoom scans
 * of a peak would otherwise dominate every sum. Per group, a k-d tree over the output
 * directions gives each sample's k nearest neighbours; the weight is the area of the
 * spherical cap reaching the k-th one divided by k (the solid angle per sample there),
 * capped at 4× the group median so points at a coverage edge stay bounded. The nearest
 * neighbour is kept for the residual-structure test. Groups are independent (each writes
 * only its own samples), so they are weighed on threads that take the next group in turn:
 * the values do not depend on the thread count. */
#include "internal.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Weights of one group whose sample indices are ids[0..n). */
static int weigh_group(gn_fit_data *d, const size_t *ids, size_t n, int k)
{
    if (n == 0)
        return 0;
    if (n < (size_t)k + 1) {
        for (size_t j = 0; j < n; j++)
            d->s[ids[j]].w = 2.0 * M_PI / (double)n;
        return 0;
    }
    double *pts = malloc(3 * n * sizeof *pts);
    double *w = malloc(n * sizeof *w);
    gn_kdtree *t = NULL;
    if (pts && w)
        for (size_t j = 0; j < n; j++)
            memcpy(&pts[3 * j], d->s[ids[j]].o, 3 * sizeof(double));
    if (!pts || !w || gn_kdtree_build(&t, pts, n) != 0) {
        free(pts);
        free(w);
        return GN_ENOMEM;
    }
    const size_t *ord = gn_kdtree_order(t);
    for (size_t r = 0; r < n; r++) {
        size_t j = ord[r], idx[32];
        double d2[32];
        int m = gn_kdtree_knn_at(t, r, k, idx, d2);
        double chord2 = m > 0 ? d2[m - 1] : 0.0;
        /* cap through a point at chord c: area 2π(1 − cos ρ) = π c² */
        w[j] = M_PI * chord2 / (double)(m > 0 ? m : 1);
        d->s[ids[j]].nn = m > 0 ? (int32_t)ids[idx[0]] : -1;
    }
    gn_kdtree_free(t);
    memcpy(pts, w, n * sizeof *w); /* reuse as scratch for the median */
    qsort(pts, n, sizeof *pts, cmp_double);
    double cap = 4.0 * pts[n / 2];
    for (size_t j = 0; j < n; j++) {
        double v = w[j];
        if (cap > 0 && v > cap)
            v = cap;
        if (!(v > 0))
            v = cap > 0 ? cap * 0.25 : 2.0 * M_PI / (double)n; /* duplicates */
        d->s[ids[j]].w = v;
    }
    free(pts);
    free(w);
    return 0;
}

/* The groups shared by the threads: each takes the next one under the lock. */
typedef struct wjob {
    gn_fit_data *d;
    const size_t *ids, *start;
    int k;
    size_t next;
    int rc;
    pthread_mutex_t lock;
} wjob;

static void *wworker(void *p)
{
    wjob *j = p;
    for (;;) {
        pthread_mutex_lock(&j->lock);
        size_t g = j->next++;
        int stop = j->rc != 0 || g >= j->d->ngroups;
        pthread_mutex_unlock(&j->lock);
        if (stop)
            return NULL;
        int rc = weigh_group(j->d, j->ids + j->start[g], j->start[g + 1] - j->start[g], j->k);
        if (rc) {
            pthread_mutex_lock(&j->lock);
            j->rc = rc;
            pthread_mutex_unlock(&j->lock);
        }
    }
}

int gn_fit_data_weights(gn_fit_data *d, int k, gn_err *e)
{
    return gn_fit_data_weights_threads(d, k, 0, e);
}

int gn_fit_data_weights_threads(gn_fit_data *d, int k, int nthreads, gn_err *e)
{
    if (k <= 0)
        k = 8;
    if (k > 32)
        k = 32;
    /* counting sort of the samples by group */
    size_t *start = calloc(d->ngroups + 1, sizeof *start);
    size_t *ids = malloc((d->n ? d->n : 1) * sizeof *ids);
    if (!start || !ids) {
        free(start);
        free(ids);
        return gn_err_set(e, GN_ENOMEM, "fit: out of memory (weights)");
    }
    for (size_t j = 0; j < d->n; j++)
        start[d->s[j].group + 1]++;
    for (size_t g = 0; g < d->ngroups; g++)
        start[g + 1] += start[g];
    size_t *fill = calloc(d->ngroups + 1, sizeof *fill);
    if (!fill) {
        free(start);
        free(ids);
        return gn_err_set(e, GN_ENOMEM, "fit: out of memory (weights)");
    }
    for (size_t j = 0; j < d->n; j++) {
        int g = d->s[j].group;
        ids[start[g] + fill[g]++] = j;
    }
    wjob j = {d, ids, start, k, 0, 0, PTHREAD_MUTEX_INITIALIZER};
    if (nthreads <= 0) {
        long nc = sysconf(_SC_NPROCESSORS_ONLN);
        nthreads = nc > 0 ? (int)nc : 1;
    }
    if (nthreads > 8)
        nthreads = 8;
    if ((size_t)nthreads > d->ngroups)
        nthreads = d->ngroups ? (int)d->ngroups : 1;
    pthread_t th[8];
    int started = 0;
    for (int t = 0; t < nthreads - 1; t++)
        if (pthread_create(&th[started], NULL, wworker, &j) == 0)
            started++;
    wworker(&j);
    for (int t = 0; t < started; t++)
        pthread_join(th[t], NULL);
    pthread_mutex_destroy(&j.lock);
    int rc = j.rc;
    free(fill);
    free(start);
    free(ids);
    if (rc)
        return gn_err_set(e, rc, "fit: out of memory (k-d tree)");
    return 0;
}
