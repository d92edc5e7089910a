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

/* The shoulders bucketed on a square grid of cell h in the tangent plane, so that "is any
 * sample within h of (x, y)" reads 3 × 3 cells instead of scanning all of them. The grid
 * spans ±ext (+2 cells); coordinates beyond it are clamped to the border cells. */
typedef struct sgrid {
    double h;
    int ng;      /* cells per axis: 2·ng + 1, centred on the peak */
    size_t *off; /* (2ng + 1)² + 1 */
    size_t *ids;
} sgrid;

static void sgrid_free(sgrid *g)
{
    free(g->off);
    free(g->ids);
    g->off = NULL;
    g->ids = NULL;
}

static int sgrid_cell(const sgrid *g, double v)
{
    long c = lround(v / g->h) + g->ng, w = 2L * g->ng;
    return (int)(c < 0 ? 0 : c > w ? w : c);
}

static int sgrid_build(sgrid *g, const double *xs, const double *ys, size_t m, double h, double ext)
{
    g->h = h;
    g->ng = (int)ceil(ext / h) + 2;
    size_t w = 2 * (size_t)g->ng + 1, nc = w * w;
    g->off = calloc(nc + 1, sizeof *g->off);
    g->ids = malloc((m ? m : 1) * sizeof *g->ids);
    size_t *fill = calloc(nc, sizeof *fill);
    if (!g->off || !g->ids || !fill) {
        free(fill);
        sgrid_free(g);
        return GN_ENOMEM;
    }
    for (size_t k = 0; k < m; k++)
        g->off[(size_t)sgrid_cell(g, xs[k]) * w + (size_t)sgrid_cell(g, ys[k]) + 1]++;
    for (size_t c = 0; c < nc; c++)
        g->off[c + 1] += g->off[c];
    for (size_t k = 0; k < m; k++) {
        size_t c = (size_t)sgrid_cell(g, xs[k]) * w + (size_t)sgrid_cell(g, ys[k]);
        g->ids[g->off[c] + fill[c]++] = k;
    }
    free(fill);
    return 0;
}

/* 1 when some sample lies closer than √r2 (r2 ≤ h²) to (x, y). */
static int near_any(const sgrid *g, const double *xs, const double *ys, double x, double y,
                    double r2)
{
    int cx = sgrid_cell(g, x), cy = sgrid_cell(g, y), w = 2 * g->ng + 1;
    for (int a = cx - 1; a <= cx + 1; a++) {
        if (a < 0 || a >= w)
            continue;
        for (int b = cy - 1; b <= cy + 1; b++) {
            if (b < 0 || b >= w)
                continue;
            size_t c = (size_t)a * (size_t)w + (size_t)b;
            for (size_t k = g->off[c]; k < g->off[c + 1]; k++) {
                double ex = xs[g->ids[k]] - x, ey = ys[g->ids[k]] - y;
                if (ex * ex + ey * ey < r2)
                    return 1;
            }
        }
    }
    return 0;
}

enum { NO = 5 }; /* centre offsets per axis */

/* The shoulders in tangent-plane coordinates and their weighted sums, and per centre offset
 * the best (sse, a, c, bx, by, ox, oy) over the width grid. */
typedef struct hfit {
    const double *xs, *ys, *vs, *ws;
    size_t m;
    double rh, sw, swy, swyy;
    double res[NO * NO][7];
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
    double s1 = h->sw, sy = h->swy, syy = h->swyy;
    for (int ix = 0; ix < NB; ix++)
        for (int iy = 0; iy < NB; iy++) {
            double bx = tan(0.3 * IP_DEG * pow(100.0, ix / (NB - 1.0)));
            double by = tan(0.3 * IP_DEG * pow(100.0, iy / (NB - 1.0)));
            /* a peak narrower than the hole is not seen by the shoulders: its height
             * would be the least squares' guess (θi = 45° of a goniod capture: 6× the
             * true top), so the widths start at the hole's radius */
            if (bx < tan(h->rh) || by < tan(h->rh))
                continue;
            double ibx = 1 / (bx * bx), iby = 1 / (by * by);
            double sgg = 0, sg = 0, sgy = 0;
            for (size_t k = 0; k < m; k++) {
                double q = 1 + dx2[k] * ibx + dy2[k] * iby;
                double g = 1 / (q * q), wg = ws[k] * g;
                sgg += wg * g, sg += wg, sgy += wg * vs[k];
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
            double sse = a * a * sgg + 2 * a * c * sg + c * c * s1 - 2 * a * sgy - 2 * c * sy + syy;
            if (sse < out[0]) {
                out[0] = sse, out[1] = a, out[2] = c, out[3] = bx, out[4] = by;
                out[5] = ox, out[6] = oy;
            }
        }
    free(dx2);
}

int gn_ip_fill_hole(const double spec[3], double (**po)[3], double **py, double **pw, size_t *pn,
                    size_t *added, int nthreads)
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
    /* the local model supplies samples on rings of spacing ST out to rout wherever no
     * measured sample lies within GAP: the hole itself and the empty sectors a scan's
     * peak patch can leave around it (goniod's, off the true peak). No such place: the
     * model would supply nothing, so it is not fitted. */
    const double ST = 0.3 * IP_DEG, GAP = 0.6 * IP_DEG;
    int nr = (int)ceil(rout / ST);
    double dr = rout / nr, tg2 = tan(GAP) * tan(GAP);
    sgrid gr;
    if (sgrid_build(&gr, xs, ys, m, tan(GAP), tan(rout))) {
        free(xs), free(ys), free(vs), free(ws);
        return GN_ENOMEM;
    }
    size_t cap = 0, gaps = 0;
    for (int k = 0; k < nr; k++) {
        double r = (k + 0.5) * dr;
        int na = (int)ceil(2 * IP_PI * sin(r) / dr);
        na = na < 6 ? 6 : na;
        cap += (size_t)na;
        for (int j = 0; j < na && m >= 8; j++) {
            double ph = 2 * IP_PI * (j + 0.5 * (k & 1)) / na;
            gaps += !near_any(&gr, xs, ys, tan(r) * cos(ph), tan(r) * sin(ph), tg2);
        }
    }
    if (gaps == 0) {
        sgrid_free(&gr);
        free(xs), free(ys), free(vs), free(ws);
        return 0;
    }
    /* the top need not sit at the hole's centre (a transmission peak's direction comes
     * from the data, a scan's peak patch from the planned η): centres on a grid of
     * NO × NO offsets within half the hole's radius; one job per offset */
    double sw = 0, swy = 0, swyy = 0;
    for (size_t k = 0; k < m; k++)
        sw += ws[k], swy += ws[k] * vs[k], swyy += ws[k] * vs[k] * vs[k];
    hfit hf = {xs, ys, vs, ws, m, rh, sw, swy, swyy, {{0}}};
    if (m >= 8)
        gn_ip_parallel(NO * NO, nthreads, fit_offset, &hf);
    double best = INFINITY, ba = 0, bc = 0, bbx = 0, bby = 0, box = 0, boy = 0;
    for (int io = 0; io < NO * NO && m >= 8; io++) {
        const double *r = hf.res[io];
        if (r[0] < best)
            best = r[0], ba = r[1], bc = r[2], bbx = r[3], bby = r[4], box = r[5], boy = r[6];
    }
    if (!isfinite(best)) {
        sgrid_free(&gr);
        free(xs), free(ys), free(vs), free(ws);
        return 0;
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
        sgrid_free(&gr);
        free(xs), free(ys), free(vs), free(ws);
        return GN_ENOMEM;
    }
    size_t np = 0;
    for (int k = 0; k < nr; k++) {
        double r0 = k * dr, r1 = (k + 1) * dr, r = 0.5 * (r0 + r1);
        int na = (int)ceil(2 * IP_PI * sin(r) / dr);
        na = na < 6 ? 6 : na;
        double wk = 2 * IP_PI * (cos(r0) - cos(r1)) / na;
        for (int j = 0; j < na; j++) {
            double ph = 2 * IP_PI * (j + 0.5 * (k & 1)) / na;
            double x = tan(r) * cos(ph), yy = tan(r) * sin(ph);
            if (near_any(&gr, xs, ys, x, yy, tg2))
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
    sgrid_free(&gr);
    free(xs), free(ys), free(vs), free(ws);
    *pn = n;
    *added = np;
    return 0;
}
