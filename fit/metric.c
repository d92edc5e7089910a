/* metric.c — the fit's metrics (notes §5): the per-sample scales that make COSL2, REL and
 * the linearised LOG metric separable residuals s·(f − y) for the projection, and the
 * error figures reported on held-out samples (cos-weighted relative RMS, log RMSE). */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

double gn_metric_scale(gn_fit_metric m, const gn_fit_sample *x, double delta, double ylin)
{
    double sw = sqrt(x->w), c = fabs(x->i[2]);
    switch (m) {
    case GN_FIT_COSL2:
        return sw * c;
    case GN_FIT_LOG:
        return sw * c / (1.0 + c * (ylin > 0 ? ylin : 0.0));
    case GN_FIT_REL:
        return sw / (x->y > delta ? x->y : delta);
    }
    return sw;
}

double gn_metric_ylin(const gn_fit_sample *all, const gn_fit_sample *x)
{
    return x->nn >= 0 ? fmax(x->y, all[x->nn].y) : x->y;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double gn_metric_delta(const gn_fit_data *d)
{
    double *v = malloc((d->n ? d->n : 1) * sizeof *v);
    if (!v)
        return 1e-12;
    size_t m = 0;
    for (size_t j = 0; j < d->n; j++)
        if (!d->s[j].held && d->s[j].y > 0)
            v[m++] = d->s[j].y;
    double r = 1e-12;
    if (m) {
        qsort(v, m, sizeof *v, cmp_double);
        r = fmax(0.1 * v[m / 2], 1e-12);
    }
    free(v);
    return r;
}

gn_fit_errors gn_fit_errors_of(const gn_fit_data *d, const gn_walter *m, int held)
{
    gn_fit_errors er = {0, NAN, NAN};
    double num = 0, den = 0, lsum = 0, wsum = 0;
    for (size_t j = 0; j < d->n; j++) {
        const gn_fit_sample *x = &d->s[j];
        if (held >= 0 && x->held != held)
            continue;
        double f = gn_walter_value(m, x->i, x->o);
        double c = fabs(x->i[2]);
        num += x->w * c * c * (f - x->y) * (f - x->y);
        den += x->w * c * c * x->y * x->y;
        double l = gn_logt(c, x->y) - gn_logt(c, f);
        lsum += x->w * l * l;
        wsum += x->w;
        er.n++;
    }
    if (er.n) {
        er.rel_rms = den > 0 ? sqrt(num / den) : NAN;
        er.log_rms = wsum > 0 ? sqrt(lsum / wsum) : NAN;
    }
    return er;
}
