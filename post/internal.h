/* internal.h — what the post module's files share: time series with linear interpolation
 * (darks, references, the monitor) and the calibration of a run. Not for other modules. */
#ifndef GN_POST_INTERNAL_H
#define GN_POST_INTERNAL_H

#include "post.h"

#include <stddef.h>

/* Run fn(arg) on nthreads threads at once (clamped to 1 … GN_POST_TEAM_MAX; the caller is
 * one of them), and return when all have: fn takes its work from arg, thread-safely, so a
 * thread that cannot be started leaves its share to the others. (team.c) */
#define GN_POST_TEAM_MAX 8
void gn_post_team(int nthreads, void *(*fn)(void *), void *arg);

/* One point of a time series: value v with its uncertainty s at time t. */
typedef struct norm_pt {
    double t, v, s;
} norm_pt;

/* Points in increasing t. */
typedef struct norm_series {
    norm_pt *p;
    size_t n, cap;
} norm_series;

int norm_series_push(norm_series *ts, double t, double v, double s);
void norm_series_free(norm_series *ts);

/* Sort by t (stable for equal times). */
void norm_series_sort(norm_series *ts);

/* Value and uncertainty at t (n ≥ 1): linear between the two points that bracket t, the
 * nearest point outside [t_0, t_last]. *k (may be NULL) gets the index of the left point
 * of the bracketing pair, clamped to [0, n − 2] (0 when n == 1). */
void norm_series_at(const norm_series *ts, double t, double *v, double *s, size_t *k);

/* Growable array of samples (a stream read into memory). */
typedef struct norm_samples {
    gn_sample *x;
    size_t n, cap;
} norm_samples;

/* gn_store_samples callback appending to a norm_samples. */
int norm_samples_collect(void *ctx, const gn_sample *smp);

/* Read every sample of every stream of `kind` of a run into *out (stored order). */
int norm_read_kind(gn_store *s, int64_t run, const char *kind, norm_samples *out, int *nstreams,
                   gn_err *e);

#define NORM_MAX_GAIN 64

struct gn_norm_cal {
    int64_t run;
    norm_series dark[NORM_MAX_GAIN]; /* per gain range: mean and std of each dark step */
    int darks;                       /* dark steps over all gains */
    norm_series ref;                 /* per beam scan: I/m (I without monitor) and σ_I/I */
    norm_series ref_m;               /* per beam scan: its mean monitor value m (or NAN) */
    norm_series mon;                 /* the monitor stream: reading at t */
    int monitor;                     /* 1: P = interp(I/m)·m(t) */
    double shot;
    int shot_known;
};

/* Group the dark samples by gain range into dark steps (dark.c). */
int norm_darks_build(gn_norm_cal *c, const norm_samples *dk, gn_err *e);

/* Dark level and read noise at gain g, time t; 0 when there is no dark at g. */
int norm_dark_at(const gn_norm_cal *c, int g, double t, double *d, double *sd);

/* Per-read detector variance (the σ_v² of post.h) of a dark-subtracted reading y. */
double norm_read_var(const gn_norm_cal *c, double sd, double y, double integ);

/* Split the reference samples into beam scans and integrate them (beam.c). */
int norm_beams_build(gn_norm_cal *c, const norm_samples *ref, gn_err *e);

#endif
