/* hole.c — filling the detector's shadow when it hides a specular peak. The pgII cannot
 * measure within a few degrees of the incident direction, so near normal incidence the
 * mirror peak's top is missing and a lobe fit can only guess it from the shoulders (it
 * comes out low: −5 % reflectance at θi = 0 on walter-iso). Here the shoulders around
 * the hole are fitted with a local elliptical peak a/(1 + (x/bx)² + (y/by)²)² + c in the
 * tangent plane of the specular direction (GGX's shape near its top; bx, by on a grid, a
 * and c ≥ 0 by least squares with the solid-angle weights), and that local model
 * supplies samples inside the hole only. Everywhere else the data stand alone. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NB 24 /* widths per axis on the grid */

static void basis(const double s[3], double e1[3], double e2[3])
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

int gn_ip_fill_hole(const double spec[3], double (**po)[3], double **py, double **pw, size_t *pn,
                    size_t *added)
{
    *added = 0;
    size_t n = *pn;
    double(*o)[3] = *po, *y = *py, *w = *pw;
    double rh = IP_PI;
    for (size_t s = 0; s < n; s++) {
        double d = gn_ip_dot(o[s], spec);
        double a = acos(d > 1 ? 1 : d < -1 ? -1 : d);
        if (a < rh)
            rh = a;
    }
    if (rh < 2 * IP_DEG || rh > 15 * IP_DEG)
        return 0; /* no hole at the peak, or no peak data near it */
    double e1[3], e2[3];
    basis(spec, e1, e2);
    double rout = rh + fmax(6 * IP_DEG, rh);
    /* the ring of shoulders: tangent-plane coordinates */
    size_t m = 0;
    double *xs = malloc(n * sizeof *xs), *ys = malloc(n * sizeof *ys), *vs = malloc(n * sizeof *vs),
           *ws = malloc(n * sizeof *ws);
    if (!xs || !ys || !vs || !ws) {
        free(xs), free(ys), free(vs), free(ws);
        return GN_ENOMEM;
    }
    for (size_t s = 0; s < n; s++) {
        double d = gn_ip_dot(o[s], spec);
        if (d < cos(rout) || !isfinite(y[s]))
            continue;
        double u = gn_ip_dot(o[s], e1) / d, v = gn_ip_dot(o[s], e2) / d; /* gnomonic */
        xs[m] = u, ys[m] = v, vs[m] = y[s], ws[m] = w[s], m++;
    }
    double best = INFINITY, ba = 0, bc = 0, bbx = 0, bby = 0;
    for (int ix = 0; ix < NB && m >= 8; ix++)
        for (int iy = 0; iy < NB; iy++) {
            double bx = tan(0.3 * IP_DEG * pow(100.0, ix / (NB - 1.0)));
            double by = tan(0.3 * IP_DEG * pow(100.0, iy / (NB - 1.0)));
            double sgg = 0, sg = 0, s1 = 0, sgy = 0, sy = 0;
            for (size_t k = 0; k < m; k++) {
                double q = 1 + xs[k] * xs[k] / (bx * bx) + ys[k] * ys[k] / (by * by);
                double g = 1 / (q * q);
                sgg += ws[k] * g * g, sg += ws[k] * g, s1 += ws[k];
                sgy += ws[k] * g * vs[k], sy += ws[k] * vs[k];
            }
            double det = sgg * s1 - sg * sg, a, c;
            if (!(fabs(det) > 1e-300))
                continue;
            a = (sgy * s1 - sg * sy) / det;
            c = (sgg * sy - sg * sgy) / det;
            if (c < 0)
                c = 0, a = sgy / sgg;
            if (a < 0)
                a = 0, c = sy / s1;
            double sse = 0;
            for (size_t k = 0; k < m; k++) {
                double q = 1 + xs[k] * xs[k] / (bx * bx) + ys[k] * ys[k] / (by * by);
                double r = a / (q * q) + c - vs[k];
                sse += ws[k] * r * r;
            }
            if (sse < best)
                best = sse, ba = a, bc = c, bbx = bx, bby = by;
        }
    free(xs), free(ys), free(vs), free(ws);
    if (!isfinite(best))
        return 0;
    /* rings inside the hole */
    enum { K = 8 };
    size_t np = 0;
    for (int k = 0; k < K; k++)
        np += 6 * (size_t)(k + 1);
    double(*no)[3] = realloc(o, (n + np) * sizeof *no);
    if (!no)
        return GN_ENOMEM;
    *po = o = no;
    double *ny = realloc(y, (n + np) * sizeof *ny);
    if (!ny)
        return GN_ENOMEM;
    *py = y = ny;
    double *nw = realloc(w, (n + np) * sizeof *nw);
    if (!nw)
        return GN_ENOMEM;
    *pw = w = nw;
    for (int k = 0; k < K; k++) {
        double r0 = rh * k / K, r1 = rh * (k + 1) / K, r = 0.5 * (r0 + r1);
        int na = 6 * (k + 1);
        double wk = 2 * IP_PI * (cos(r0) - cos(r1)) / na;
        for (int j = 0; j < na; j++) {
            double ph = 2 * IP_PI * (j + 0.5 * (k & 1)) / na;
            double *d = o[n];
            for (int q = 0; q < 3; q++)
                d[q] = cos(r) * spec[q] + sin(r) * (cos(ph) * e1[q] + sin(ph) * e2[q]);
            double u = tan(r) * cos(ph), v = tan(r) * sin(ph);
            double q2 = 1 + u * u / (bbx * bbx) + v * v / (bby * bby);
            y[n] = ba / (q2 * q2) + bc;
            w[n] = wk;
            n++;
        }
    }
    *pn = n;
    *added = np;
    return 0;
}
