/* hole.c — filling the gaps of the samples around a peak. The pgII cannot measure within a
 * few degrees of the incident direction, so near normal incidence the mirror peak's top is
 * missing; goniod's transmission scan has rows of constant θo 4° apart and a peak patch
 * planned for an η that may be wrong, so the refracted peak can sit between rows with whole
 * sectors around it unsampled. There a lobe fit's finest lobes are seen only through their
 * tails and the least squares sets them at will (T(30°) = 1.58 instead of 0.81 on a goniod
 * capture of the Walter sample). Here the samples within ≈ 6° of the peak are fitted with a
 * local elliptical peak a/(1 + ((x−x0)/bx)² + ((y−y0)/by)²)² + c in the tangent plane of
 * the peak direction (GGX's shape near its top; centre offset, bx, by on a grid, widths no
 * narrower than the hole, a and c ≥ 0 by least squares with the solid-angle weights), and
 * that local model supplies samples where no measured sample lies within 0.6° only.
 * Everywhere else the data stand alone. */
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
    if (rh > 15 * IP_DEG)
        return 0; /* no peak data near it */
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
    /* the top need not sit at the hole's centre (a transmission peak's direction comes
     * from the data, a scan's peak patch from the planned η): centres on a grid of
     * NO × NO offsets within half the hole's radius */
    enum { NO = 5 };
    double best = INFINITY, ba = 0, bc = 0, bbx = 0, bby = 0, box = 0, boy = 0;
    for (int io = 0; io < NO * NO && m >= 8; io++)
        for (int ix = 0; ix < NB; ix++)
            for (int iy = 0; iy < NB; iy++) {
                double ox = tan(fmax(rh, IP_DEG)) * 0.5 * (2.0 * (io % NO) / (NO - 1) - 1);
                double oy = tan(fmax(rh, IP_DEG)) * 0.5 * (2.0 * (io / NO) / (NO - 1) - 1);
                double bx = tan(0.3 * IP_DEG * pow(100.0, ix / (NB - 1.0)));
                double by = tan(0.3 * IP_DEG * pow(100.0, iy / (NB - 1.0)));
                /* a peak narrower than the hole is not seen by the shoulders: its height
                 * would be the least squares' guess (θi = 45° of a goniod capture: 6× the
                 * true top), so the widths start at the hole's radius */
                if (bx < tan(rh) || by < tan(rh))
                    continue;
                double sgg = 0, sg = 0, s1 = 0, sgy = 0, sy = 0;
                for (size_t k = 0; k < m; k++) {
                    double dx = (xs[k] - ox) / bx, dy = (ys[k] - oy) / by;
                    double q = 1 + dx * dx + dy * dy;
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
                    double dx = (xs[k] - ox) / bx, dy = (ys[k] - oy) / by;
                    double q = 1 + dx * dx + dy * dy;
                    double r = a / (q * q) + c - vs[k];
                    sse += ws[k] * r * r;
                }
                if (sse < best)
                    best = sse, ba = a, bc = c, bbx = bx, bby = by, box = ox, boy = oy;
            }
    if (!isfinite(best)) {
        free(xs), free(ys), free(vs), free(ws);
        return 0;
    }
    /* the local model supplies samples on rings of spacing ST out to rout wherever no
     * measured sample lies within GAP: the hole itself and the empty sectors a scan's
     * peak patch can leave around it (goniod's, off the true peak) */
    const double ST = 0.3 * IP_DEG, GAP = 0.6 * IP_DEG;
    int nr = (int)ceil(rout / ST);
    double dr = rout / nr;
    size_t cap = 0;
    for (int k = 0; k < nr; k++) {
        double r = (k + 0.5) * dr;
        int na = (int)ceil(2 * IP_PI * sin(r) / dr);
        cap += (size_t)(na < 6 ? 6 : na);
    }
    double(*no)[3] = realloc(o, (n + cap) * sizeof *no);
    double *ny = no ? realloc(y, (n + cap) * sizeof *ny) : NULL;
    double *nw = ny ? realloc(w, (n + cap) * sizeof *nw) : NULL;
    if (no)
        *po = o = no;
    if (ny)
        *py = y = ny;
    if (nw)
        *pw = w = nw;
    if (!nw) {
        free(xs), free(ys), free(vs), free(ws);
        return GN_ENOMEM;
    }
    size_t np = 0;
    double tg2 = tan(GAP) * tan(GAP);
    for (int k = 0; k < nr; k++) {
        double r0 = k * dr, r1 = (k + 1) * dr, r = 0.5 * (r0 + r1);
        int na = (int)ceil(2 * IP_PI * sin(r) / dr);
        na = na < 6 ? 6 : na;
        double wk = 2 * IP_PI * (cos(r0) - cos(r1)) / na;
        for (int j = 0; j < na; j++) {
            double ph = 2 * IP_PI * (j + 0.5 * (k & 1)) / na;
            double x = tan(r) * cos(ph), yy = tan(r) * sin(ph);
            int near = 0;
            for (size_t q = 0; q < m && !near; q++) {
                double ex = xs[q] - x, ey = ys[q] - yy;
                near = ex * ex + ey * ey < tg2;
            }
            if (near)
                continue;
            double *d = o[n];
            for (int q = 0; q < 3; q++)
                d[q] = cos(r) * spec[q] + sin(r) * (cos(ph) * e1[q] + sin(ph) * e2[q]);
            double u = (x - box) / bbx, v = (yy - boy) / bby;
            double q2 = 1 + u * u + v * v;
            y[n] = ba / (q2 * q2) + bc;
            w[n] = wk;
            n++, np++;
        }
    }
    free(xs), free(ys), free(vs), free(ws);
    *pn = n;
    *added = np;
    return 0;
}
