/* series.c — time series for the calibration tables: appending, sorting, and linear
 * interpolation in time between the bracketing points (nearest outside), plus the
 * in-memory sample arrays the normaliser reads streams into. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

int norm_series_push(norm_series *ts, double t, double v, double s)
{
    if (ts->n == ts->cap) {
        size_t cap = ts->cap ? 2 * ts->cap : 16;
        norm_pt *p = realloc(ts->p, cap * sizeof *p);
        if (!p)
            return GN_ENOMEM;
        ts->p = p;
        ts->cap = cap;
    }
    ts->p[ts->n++] = (norm_pt){t, v, s};
    return 0;
}

void norm_series_free(norm_series *ts)
{
    free(ts->p);
    memset(ts, 0, sizeof *ts);
}

void norm_series_sort(norm_series *ts)
{
    /* Insertion sort: the series arrive (almost) in time order, and it is stable. */
    for (size_t k = 1; k < ts->n; k++) {
        norm_pt x = ts->p[k];
        size_t j = k;
        while (j > 0 && ts->p[j - 1].t > x.t) {
            ts->p[j] = ts->p[j - 1];
            j--;
        }
        ts->p[j] = x;
    }
}

void norm_series_at(const norm_series *ts, double t, double *v, double *s, size_t *k)
{
    const norm_pt *p = ts->p;
    size_t n = ts->n;
    if (n == 1 || t <= p[0].t) {
        *v = p[0].v;
        *s = p[0].s;
        if (k)
            *k = 0;
        return;
    }
    if (t >= p[n - 1].t) {
        *v = p[n - 1].v;
        *s = p[n - 1].s;
        if (k)
            *k = n - 2;
        return;
    }
    size_t lo = 0, hi = n - 1; /* p[lo].t < t < p[hi].t, or equal at lo */
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (p[mid].t <= t)
            lo = mid;
        else
            hi = mid;
    }
    double dt = p[hi].t - p[lo].t;
    double w = dt > 0 ? (t - p[lo].t) / dt : 0;
    *v = p[lo].v + w * (p[hi].v - p[lo].v);
    *s = p[lo].s + w * (p[hi].s - p[lo].s);
    if (k)
        *k = lo;
}

int norm_samples_collect(void *ctx, const gn_sample *smp)
{
    norm_samples *a = ctx;
    if (a->n == a->cap) {
        size_t cap = a->cap ? 2 * a->cap : 4096;
        gn_sample *x = realloc(a->x, cap * sizeof *x);
        if (!x)
            return GN_ENOMEM;
        a->x = x;
        a->cap = cap;
    }
    a->x[a->n++] = *smp;
    return 0;
}

typedef struct kind_ctx {
    gn_store *s;
    const char *kind;
    norm_samples *out;
    int n;
    gn_err *e;
} kind_ctx;

static int on_stream(void *ctx, const gn_stream_info *si)
{
    kind_ctx *k = ctx;
    if (strcmp(si->kind, k->kind) != 0)
        return 0;
    k->n++;
    int rc = gn_store_samples(k->s, si->id, norm_samples_collect, k->out, k->e);
    if (rc == GN_ENOMEM)
        gn_err_set(k->e, rc, "run %lld: out of memory reading stream %lld", (long long)si->run,
                   (long long)si->id);
    return rc;
}

int norm_read_kind(gn_store *s, int64_t run, const char *kind, norm_samples *out, int *nstreams,
                   gn_err *e)
{
    kind_ctx k = {s, kind, out, 0, e};
    int rc = gn_store_streams(s, run, on_stream, &k, e);
    if (nstreams)
        *nstreams = k.n;
    return rc;
}
