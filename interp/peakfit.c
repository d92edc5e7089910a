/* peakfit.c — the local peak model of hole.c: a/(1 + ((x−x0)/bx)² + ((y−y0)/by)²)² + c in
 * the gnomonic tangent plane of a peak direction (GGX's shape near its top), fitted to the
 * samples around the peak by least squares with their solid-angle weights. The widths come
 * from a log grid (0.3° … 30°) no narrower than the hole, or are given (a narrower peak's
 * widths borrowed from an incidence that sees its peak, gn_ip_peak_survey); a and c ≥ 0
 * are solved in closed form per width pair; the centre offset is searched on a grid. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

#define NB 24    /* widths per axis on the grid */
enum { NO = 5 }; /* centre offsets per axis */

void gn_ip_peak_basis(const double s[3], double e1[3], double e2[3])
{
    double t[3] = {0, 0, 0};
    if (fabs(s[2]) > 0.999) { /* at the pole: the surface axes */
        e1[0] = 1, e1[1] = 0, e1[2] = 0;
    } else { /* in the incidence plane, then across */
        t[2] = 1;
        double d = gn_ip_dot(t, s);
        for (int k = 0; k < 3; k++)
            e1[k] = t[k] - d * s[k];
        gn_ip_norm(e1);
    }
    e2[0] = s[1] * e1[2] - s[2] * e1[1];
    e2[1] = s[2] * e1[0] - s[0] * e1[2];
    e2[2] = s[0] * e1[1] - s[1] * e1[0];
}

static double grid_width(int i)
{
    return tan(0.3 * IP_DEG * pow(100.0, i / (NB - 1.0)));
}

/* The shoulders and their weighted sums, and per centre offset the best
 * (sse, a, c, bx, by, ox, oy, at floor) over the width pairs. */
typedef struct hfit {
    const double *xs, *ys, *vs, *ws;
    size_t m;
    double rh, sw, swy, swyy;
    const double *fixw;
    double res[NO * NO][8];
} hfit;

/* One centre offset io: a least-squares (a, c ≥ 0) per width pair (bx, by), the first
 * smallest sse kept in (ix, iy) order. The sse comes from the normal sums in closed form
 * (Σw(ag + c − v)² expanded), one pass over the samples per pair. */
static void fit_offset(void *ctx, size_t io)
{
    hfit *h = ctx;
    double *out = h->res[io];
    out[0] = INFINITY;
    double ox = tan(fmax(h->rh, IP_DEG)) * 0.5 * (2.0 * (double)(io % NO) / (NO - 1) - 1);
    double oy = tan(fmax(h->rh, IP_DEG)) * 0.5 * (2.0 * (double)(io / NO) / (NO - 1) - 1);
    size_t m = h->m;
    double *dx2 = malloc(2 * m * sizeof *dx2);
    if (!dx2)
        return; /* this offset is left out */
    double *dy2 = dx2 + m;
    for (size_t k = 0; k < m; k++) {
        double dx = h->xs[k] - ox, dy = h->ys[k] - oy;
        dx2[k] = dx * dx, dy2[k] = dy * dy;
    }
    const double *ws = h->ws, *vs = h->vs;
    double s1 = h->sw, sy = h->swy, syy = h->swyy, tb[NB], ib[NB], trh = tan(h->rh);
    int nbx = NB, nby = NB, i0 = NB;
    if (h->fixw) { /* the one given pair */
        tb[0] = h->fixw[0], tb[1] = h->fixw[1];
        ib[0] = 1 / (tb[0] * tb[0]), ib[1] = 1 / (tb[1] * tb[1]);
        nbx = 1, nby = 1;
    } else {
        for (int i = 0; i < NB; i++) {
            tb[i] = grid_width(i);
            ib[i] = 1 / (tb[i] * tb[i]);
            if (i0 == NB && tb[i] >= trh)
                i0 = i;
        }
    }
    for (int ix = 0; ix < nbx; ix++) {
        /* a peak narrower than the hole is not seen by the shoulders: its height would be
         * the least squares' guess (θi = 45° of a goniod capture: 6× the true top), so the
         * widths start at the hole's radius */
        if (!h->fixw && tb[ix] < trh)
            continue;
        /* every by at once, each sum over the samples in sample order as one pair alone
         * would take it (the lanes are independent) */
        double sgg[NB] = {0}, sg[NB] = {0}, sgy[NB] = {0}, ibx = ib[ix];
        const double *iby = h->fixw ? ib + 1 : ib;
        for (size_t k = 0; k < m; k++) {
            double t = 1 + dx2[k] * ibx, dy = dy2[k], wk = ws[k], vk = vs[k];
            for (int iy = 0; iy < nby; iy++) {
                double q = t + dy * iby[iy];
                double g = 1 / (q * q), wg = wk * g;
                sgg[iy] += wg * g, sg[iy] += wg, sgy[iy] += wg * vk;
            }
        }
        for (int iy = 0; iy < nby; iy++) {
            double by = h->fixw ? tb[1] : tb[iy];
            if (!h->fixw && by < trh)
                continue;
            double det = sgg[iy] * s1 - sg[iy] * sg[iy], a, c;
            if (!(fabs(det) > 1e-300))
                continue;
            a = (sgy[iy] * s1 - sg[iy] * sy) / det;
            c = (sgg[iy] * sy - sg[iy] * sgy[iy]) / det;
            if (c < 0)
                c = 0, a = sgy[iy] / sgg[iy];
            if (a < 0)
                a = 0, c = sy / s1;
            double sse = a * a * sgg[iy] + 2 * a * c * sg[iy] + c * c * s1 - 2 * a * sgy[iy] -
                         2 * c * sy + syy;
            if (sse < out[0]) {
                out[0] = sse, out[1] = a, out[2] = c, out[3] = tb[ix], out[4] = by;
                out[5] = ox, out[6] = oy;
                out[7] = !h->fixw && (ix == i0 || iy == i0);
            }
        }
    }
    free(dx2);
}

int gn_ip_peak_fit(const double *xs, const double *ys, const double *vs, const double *ws, size_t m,
                   double rh, const double *fixw, int nthreads, ip_peak *out)
{
    out->sse = INFINITY;
    if (m < 8)
        return 1;
    double sw = 0, swy = 0, swyy = 0;
    for (size_t k = 0; k < m; k++)
        sw += ws[k], swy += ws[k] * vs[k], swyy += ws[k] * vs[k] * vs[k];
    hfit *hf = malloc(sizeof *hf);
    if (!hf)
        return GN_ENOMEM;
    *hf = (hfit){xs, ys, vs, ws, m, rh, sw, swy, swyy, fixw, {{0}}};
    gn_ip_parallel(NO * NO, nthreads, fit_offset, hf);
    for (int io = 0; io < NO * NO; io++) {
        const double *r = hf->res[io];
        if (r[0] < out->sse)
            *out = (ip_peak){r[0], r[1], r[2], r[3], r[4], r[5], r[6], (int)r[7]};
    }
    free(hf);
    return isfinite(out->sse) ? 0 : 1;
}

int gn_ip_peak_survey(const double spec[3], const double (*o)[3], const double *y, const double *w,
                      size_t n, int nthreads, ip_peak *out)
{
    double rh = IP_PI;
    for (size_t s = 0; s < n; s++) {
        double d = gn_ip_dot(o[s], spec);
        double a = acos(d > 1 ? 1 : d < -1 ? -1 : d);
        if (isfinite(y[s]) && a < rh)
            rh = a;
    }
    if (rh > 15 * IP_DEG)
        return 1;
    double e1[3], e2[3], rout = rh + fmax(6 * IP_DEG, rh);
    gn_ip_peak_basis(spec, e1, e2);
    double *xs = malloc(4 * (n ? n : 1) * sizeof *xs);
    if (!xs)
        return GN_ENOMEM;
    double *ys = xs + n, *vs = ys + n, *ws = vs + n;
    size_t m = 0;
    for (size_t s = 0; s < n; s++) {
        double d = gn_ip_dot(o[s], spec);
        if (d < cos(rout) || !isfinite(y[s]))
            continue;
        xs[m] = gn_ip_dot(o[s], e1) / d, ys[m] = gn_ip_dot(o[s], e2) / d;
        vs[m] = y[s], ws[m] = w[s], m++;
    }
    int rc = gn_ip_peak_fit(xs, ys, vs, ws, m, rh, NULL, nthreads, out);
    /* the grid's widths are 22 % apart: refined between them by a pattern search, each
     * axis in turn, the step halved (in log) four times */
    double st = pow(100.0, 1.0 / (NB - 1.0));
    for (int r = 0; r < 4 && rc == 0 && !out->floor; r++) {
        st = sqrt(st);
        for (int ax = 0; ax < 2 && rc == 0; ax++)
            for (int sg = 0; sg < 2 && rc == 0; sg++) {
                double fw[2] = {out->bx, out->by};
                fw[ax] *= sg ? 1 / st : st;
                ip_peak t;
                int tr = gn_ip_peak_fit(xs, ys, vs, ws, m, rh, fw, nthreads, &t);
                if (tr == GN_ENOMEM)
                    rc = tr;
                else if (tr == 0 && t.sse < out->sse)
                    *out = t;
            }
    }
    free(xs);
    if (rc)
        return rc;
    /* seen: the nearest sample within a third of the narrower width, the widths neither
     * at the grid's floor nor at its top, and a peak above the floor level c */
    double wmin = fmin(out->bx, out->by);
    if (out->floor || tan(rh) > wmin / 3 || fmax(out->bx, out->by) >= grid_width(NB - 1) ||
        !(out->a > out->c))
        return 1;
    return 0;
}
