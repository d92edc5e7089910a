/* normtest.h — what the normaliser tests share: the normalised samples of a run read back
 * from the database (with their stream's incident direction), run through the library or
 * the gonio binary, and small statistics (median, weighted line fit). */
#ifndef GN_NORMTEST_H
#define GN_NORMTEST_H

#include "capture.h"
#include "post.h"
#include "store.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct nt_sample {
    double theta_i;
    int hemi;
    gn_sample x;
} nt_sample;

typedef struct nt_set {
    nt_sample *v;
    size_t n, cap;
    int streams;
    double cur_ti;
    int cur_h;
} nt_set;

static inline int nt_on_sample(void *ctx, const gn_sample *x)
{
    nt_set *s = ctx;
    if (s->n == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 4096;
        s->v = realloc(s->v, s->cap * sizeof *s->v);
    }
    s->v[s->n++] = (nt_sample){s->cur_ti, s->cur_h, *x};
    return 0;
}

typedef struct nt_ctx {
    gn_store *st;
    nt_set *s;
    int normalised; /* 1: the normalise streams; 0: the raw primaries */
} nt_ctx;

static inline int nt_on_stream(void *ctx, const gn_stream_info *si)
{
    nt_ctx *c = ctx;
    int norm = si->source && strcmp(si->source, "normalise") == 0;
    if (strcmp(si->kind, "primary") != 0 || norm != c->normalised)
        return 0;
    c->s->streams++;
    c->s->cur_ti = si->theta_i;
    c->s->cur_h = si->hemisphere;
    gn_err e;
    gn_err_clear(&e);
    return gn_store_samples(c->st, si->id, nt_on_sample, c->s, &e);
}

/* The (normalised or raw) primary samples of a run; 0 ok. */
static inline int nt_load(const char *db, int64_t run, int normalised, nt_set *s)
{
    memset(s, 0, sizeof *s);
    gn_err e;
    gn_err_clear(&e);
    gn_store *st = NULL;
    int rc = gn_store_open(&st, db, GN_STORE_RDONLY, &e);
    nt_ctx c = {st, s, normalised};
    if (!rc)
        rc = gn_store_streams(st, run, nt_on_stream, &c, &e);
    gn_store_close(st);
    return rc;
}

static inline int nt_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median of v[0..n) (reorders v). */
static inline double nt_median(double *v, size_t n)
{
    if (!n)
        return NAN;
    qsort(v, n, sizeof *v, nt_cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Weighted least-squares line y = a + b·x; *sb the standard error of b. */
static inline void nt_line(const double *x, const double *y, const double *w, size_t n, double *a,
                           double *b, double *sb)
{
    double S = 0, Sx = 0, Sy = 0, Sxx = 0, Sxy = 0;
    for (size_t k = 0; k < n; k++) {
        S += w[k], Sx += w[k] * x[k], Sy += w[k] * y[k];
        Sxx += w[k] * x[k] * x[k], Sxy += w[k] * x[k] * y[k];
    }
    double D = S * Sxx - Sx * Sx;
    *b = (S * Sxy - Sx * Sy) / D;
    *a = (Sy - *b * Sx) / S;
    *sb = sqrt(S / D);
}

#endif
