/* dark.c — the dark table: the shutter-closed reads of a run grouped per gain range into
 * dark steps, each step reduced to (mean time, mean, std, n), and the dark level and read
 * noise at any (gain, time) by linear interpolation between the bracketing steps of that
 * gain only — a dark of another gain range is never used.
 *
 * Step rule: the reads of one gain, in time order, start a new step where the gap to the
 * previous read exceeds max(5 s, 50 × the median gap between reads of that gain). The
 * reads of one step are milliseconds apart (N reads at ~1 kHz, a range switch between
 * gains); dark steps are minutes to hours apart on any plan's cadence. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Reduce reads p[0..n) (sorted by t) into steps appended to out. */
static int steps_of(const norm_pt *p, size_t n, norm_series *out, int *nsteps)
{
    if (n == 0)
        return 0;
    double split = 5.0;
    if (n > 2) {
        double *gap = malloc((n - 1) * sizeof *gap);
        if (!gap)
            return GN_ENOMEM;
        for (size_t k = 0; k + 1 < n; k++)
            gap[k] = p[k + 1].t - p[k].t;
        qsort(gap, n - 1, sizeof *gap, cmp_double);
        double med = gap[(n - 1) / 2];
        free(gap);
        if (50 * med > split)
            split = 50 * med;
    }
    size_t a = 0;
    for (size_t k = 1; k <= n; k++) {
        if (k < n && p[k].t - p[k - 1].t <= split)
            continue;
        /* step p[a..k): two-pass mean and sample standard deviation */
        double st = 0, sv = 0, m = (double)(k - a);
        for (size_t j = a; j < k; j++)
            st += p[j].t, sv += p[j].v;
        st /= m, sv /= m;
        double ss = 0;
        for (size_t j = a; j < k; j++)
            ss += (p[j].v - sv) * (p[j].v - sv);
        double sd = k - a > 1 ? sqrt(ss / (m - 1)) : 0;
        if (norm_series_push(out, st, sv, sd))
            return GN_ENOMEM;
        (*nsteps)++;
        a = k;
    }
    return 0;
}

int norm_darks_build(gn_norm_cal *c, const norm_samples *dk, gn_err *e)
{
    norm_series reads[NORM_MAX_GAIN] = {{0}};
    int rc = 0;
    for (size_t k = 0; k < dk->n && !rc; k++) {
        const gn_sample *x = &dk->x[k];
        if (isnan(x->t) || !isfinite(x->v[0]))
            continue; /* a read without a time cannot be placed */
        if (x->gain < 0 || x->gain >= NORM_MAX_GAIN) {
            rc = gn_err_set(e, GN_ERANGE, "run %lld: dark stream %lld: gain range %d outside 0–%d",
                            (long long)c->run, (long long)x->stream, x->gain, NORM_MAX_GAIN - 1);
            break;
        }
        if (norm_series_push(&reads[x->gain], x->t, x->v[0], 0))
            rc = gn_err_set(e, GN_ENOMEM, "run %lld: out of memory (darks)", (long long)c->run);
    }
    for (int g = 0; g < NORM_MAX_GAIN && !rc; g++) {
        norm_series_sort(&reads[g]);
        if (steps_of(reads[g].p, reads[g].n, &c->dark[g], &c->darks))
            rc = gn_err_set(e, GN_ENOMEM, "run %lld: out of memory (darks)", (long long)c->run);
    }
    for (int g = 0; g < NORM_MAX_GAIN; g++)
        norm_series_free(&reads[g]);
    return rc;
}

int norm_dark_at(const gn_norm_cal *c, int g, double t, double *d, double *sd)
{
    if (g < 0 || g >= NORM_MAX_GAIN || c->dark[g].n == 0)
        return 0;
    norm_series_at(&c->dark[g], t, d, sd, NULL);
    return 1;
}

double norm_read_var(const gn_norm_cal *c, double sd, double y, double integ)
{
    double ims = isnan(integ) ? 1 : integ / 1e-3;
    return sd * sd + c->shot * fabs(y) / (ims > 1 ? ims : 1);
}
