/* hole.c — filling the gaps of the samples around a peak. The pgII cannot measure within a
 * few degrees of the incident direction, so near normal incidence the mirror peak's top is
 * missing; goniod's transmission scan has rows of constant θo 4° apart and a peak patch
 * planned for an η that may be wrong, so the refracted peak can sit between rows with whole
 * sectors around it unsampled. There a lobe fit's finest lobes are seen only through their
 * tails and the least squares sets them at will (T(30°) = 1.58 instead of 0.81 on a goniod
 * capture of the Walter sample). Here the samples within ≈ 6° of the peak are fitted with a
 * local elliptical peak a/(1 + ((x−x0)/bx)² + ((y−y0)/by)²)² + c in the tangent plane of
 * the peak direction (GGX's shape near its top; centre offset, bx, by on a grid, widths no
 * narrower than the hole, a and c ≥ 0 by least squares with the solid-angle weights;
 * peakfit.c), and that local model supplies samples where no measured sample lies within
 * 0.6° only. A peak narrower than the hole (normal incidence: α 0.05 behind a 6.5° shadow,
 * R(0°) 3.5 % low) pins those widths at the hole's radius; then the widths of the same
 * peak where another incidence sees it whole are tried (the caller's donor), mapped by the
 * microfacet Jacobian, and kept when they fit the shoulders no worse than twice the other
 * widths' error (R(0°) +0.2 %).
 * Near grazing incidence the mirror peak also runs past the data's last θo (pgII: 84.6° at
 * θi 75°, where 4.5 % of the albedo lies beyond 85°); there, within rgraze of the peak and
 * up to θo 89°, the edge's own BSDF is continued outward (the DSF then falls with |cos θo|),
 * so the lobes are not left to their Gaussian tails. Everywhere else the data stand alone. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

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

/* The measured samples within EDGE_BAND of the data's most grazing θo: what continues
 * beyond the edge. */
#define EDGE_BAND (3.0 * IP_DEG)
#define EDGE_AVG (0.5 * IP_DEG)
/* No filling beyond θo 89°: the lobe fit's residuals are in BSDF (DSF/|cos θo|), so fill
 * samples at the horizon dominate it (filled to 90°: R truth log RMS 0.078 → 0.143 on
 * walter-iso, the lobes near the peak pulled to fit them; 89°: 0.072). */
#define GRAZE_ZMAX (89.0 * IP_DEG)
typedef struct edge {
    double (*o)[3];
    double *y;
    size_t n;
    double zmin; /* no filling more grazing than this |cos θo| */
    /* the azimuth index (edge_index): the samples in increasing φ, and the bounds of their
     * |cos θ| and sin θ that bound a dot product from the azimuth difference alone */
    size_t *ord;
    double *phi; /* φ of ord[j] */
    double zmax, smin, smax;
    unsigned char *mark; /* edge_value's scratch (n, zero between calls) */
} edge;

static void edge_free(edge *g)
{
    free(g->o);
    free(g->y);
    free(g->ord);
    free(g->phi);
    free(g->mark);
}

typedef struct phik {
    double phi;
    size_t k;
} phik;

static int cmp_phik(const void *a, const void *b)
{
    const phik *x = a, *y = b;
    return x->phi < y->phi ? -1 : x->phi > y->phi ? 1 : (x->k > y->k) - (x->k < y->k);
}

/* Build g's azimuth index. 0 or GN_ENOMEM. */
static int edge_index(edge *g)
{
    g->zmax = 0, g->smin = 1, g->smax = 0;
    if (g->n == 0)
        return 0;
    phik *t = malloc(g->n * sizeof *t);
    g->ord = malloc(g->n * sizeof *g->ord);
    g->phi = malloc(g->n * sizeof *g->phi);
    if (!t || !g->ord || !g->phi) {
        free(t);
        return GN_ENOMEM;
    }
    for (size_t k = 0; k < g->n; k++) {
        const double *v = g->o[k];
        double z = fabs(v[2]), sn = sqrt(fmax(0, 1 - v[2] * v[2]));
        g->zmax = fmax(g->zmax, z);
        g->smin = fmin(g->smin, sn);
        g->smax = fmax(g->smax, sn);
        t[k].phi = atan2(v[1], v[0]);
        t[k].k = k;
    }
    qsort(t, g->n, sizeof *t, cmp_phik);
    for (size_t j = 0; j < g->n; j++)
        g->ord[j] = t[j].k, g->phi[j] = t[j].phi;
    free(t);
    return 0;
}

/* An upper bound of d·o over the edge samples o whose azimuth differs from d's by a
 * (0 ≤ a ≤ π): z_d·z_o + s_d·s_o·cos a, with |z_o| ≤ zmax (one side) and s_o in
 * [smin, smax]; a little above it, so rounding cannot cut off the true maximum. */
static double edge_bound(const edge *g, double zd, double sd, double a)
{
    double c = cos(a);
    return zd * g->zmax + sd * (c >= 0 ? g->smax : g->smin) * c + 1e-12;
}

/* Visit the edge samples in order of azimuth distance from d's, both ways, while the bound
 * at that distance is ≥ floor (lower floor: more samples); fn gets each sample's index.
 * Every sample with d·o ≥ floor is visited (the others may be). */
static void edge_scan(const edge *g, const double d[3], double (*floorf_)(void *),
                      void (*fn)(void *, size_t), void *ctx)
{
    size_t n = g->n;
    if (n == 0)
        return;
    double pd = atan2(d[1], d[0]), zd = fabs(d[2]), sd = sqrt(fmax(0, 1 - d[2] * d[2]));
    size_t lo = 0, hi = n; /* first index with phi ≥ pd */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (g->phi[mid] < pd)
            lo = mid + 1;
        else
            hi = mid;
    }
    size_t r = lo % n, l = (lo + n - 1) % n, seen = 0;
    int rdone = 0, ldone = 0;
    while (seen < n && !(rdone && ldone)) {
        if (!rdone) {
            double a = fabs(g->phi[r] - pd);
            a = a > M_PI ? 2 * M_PI - a : a;
            if (edge_bound(g, zd, sd, a) < floorf_(ctx)) {
                rdone = 1;
            } else {
                fn(ctx, g->ord[r]);
                r = (r + 1) % n;
                if (++seen >= n)
                    break;
            }
        }
        if (!ldone) {
            double a = fabs(g->phi[l] - pd);
            a = a > M_PI ? 2 * M_PI - a : a;
            if (edge_bound(g, zd, sd, a) < floorf_(ctx)) {
                ldone = 1;
            } else {
                fn(ctx, g->ord[l]);
                l = (l + n - 1) % n;
                ++seen;
            }
        }
    }
}

/* The nearest search of edge_nearest / edge_value: the largest dot and its sample (the
 * lowest index among equal dots, as a scan in index order finds it). */
typedef struct near_s {
    const edge *g;
    const double *d;
    double best;
    size_t kb;
} near_s;

static double near_floor(void *p)
{
    return ((near_s *)p)->best;
}

static void near_visit(void *p, size_t k)
{
    near_s *q = p;
    double c = gn_ip_dot(q->g->o[k], q->d);
    if (c > q->best || (c == q->best && k < q->kb))
        q->best = c, q->kb = k;
}

/* The nearest edge sample to d (index; g->n when there is none), found through the
 * azimuth index: the same sample as a scan of all of them. */
static size_t edge_nearest(const edge *g, const double d[3], double *best)
{
    near_s q = {g, d, -2, g->n};
    edge_scan(g, d, near_floor, near_visit, &q);
    if (best)
        *best = q.best;
    return q.kb;
}

/* The samples with d·o ≥ cmin, marked for a sum in index order. */
typedef struct within_s {
    const edge *g;
    const double *d;
    double cmin;
    unsigned char *mark;
    size_t lo, hi; /* the marked index range */
} within_s;

static double within_floor(void *p)
{
    return ((within_s *)p)->cmin;
}

static void within_visit(void *p, size_t k)
{
    within_s *q = p;
    if (gn_ip_dot(q->g->o[k], q->d) >= q->cmin) {
        q->mark[k] = 1;
        q->lo = k < q->lo ? k : q->lo;
        q->hi = k + 1 > q->hi ? k + 1 : q->hi;
    }
}

/* The BSDF continued past the data's edge at d: the mean of the edge samples within
 * EDGE_AVG of the nearest one's angle (the last measured values along d's azimuth; the
 * DSF then falls with |cos θo| to 0 at the horizon), summed in index order as a plain scan
 * would. 0 without edge samples. */
static double edge_value(const edge *g, const double d[3])
{
    if (g->n == 0)
        return 0;
    double best;
    edge_nearest(g, d, &best);
    double amin = acos(best > 1 ? 1 : best), cmin = cos(amin + EDGE_AVG), sy = 0;
    size_t cnt = 0;
    unsigned char *mark = g->mark;
    within_s q = {g, d, cmin, mark, g->n, 0};
    edge_scan(g, d, within_floor, within_visit, &q);
    for (size_t k = q.lo; k < q.hi; k++)
        if (mark[k]) {
            sy += g->y[k], cnt++;
            mark[k] = 0;
        }
    return sy / (double)cnt;
}

/* Whether the point at angle r, azimuth ph about spec (tangent frame e1, e2) may be filled:
 * on the peak's side of the surface (side·z > 0), and beyond the hole's radius (inner 0)
 * only past the data's edge: more grazing than the nearest edge sample. */
static int fill_here(const edge *g, const double spec[3], const double e1[3], const double e2[3],
                     double r, double ph, int inner, double side)
{
    double d[3];
    for (int q = 0; q < 3; q++)
        d[q] = cos(r) * spec[q] + sin(r) * (cos(ph) * e1[q] + sin(ph) * e2[q]);
    if (!(side * d[2] > 0))
        return 0;
    if (inner)
        return 1;
    if (fabs(d[2]) < g->zmin)
        return 0;
    if (fabs(d[2]) >= g->zmax)
        return 0; /* no edge sample is less grazing than d: none can be the nearest's test */
    size_t k = edge_nearest(g, d, NULL);
    return k < g->n && fabs(d[2]) < fabs(g->o[k][2]);
}

/* A borrowed pair of widths is taken when it explains the shoulders no worse than
 * DONOR_SSE × the best pair no narrower than the hole. */
#define DONOR_SSE 2.0

/* The horizontal direction of a peak's plane (its basis' e1 over the surface). */
static void horiz(const double s[3], double h[2])
{
    double r = hypot(s[0], s[1]);
    if (fabs(s[2]) > 0.999 || !(r > 0))
        h[0] = 1, h[1] = 0; /* gn_ip_peak_basis' pole axes */
    else
        h[0] = s[0] / r, h[1] = s[1] / r;
}

/* The donor's peak widths as they would appear around spec: a microfacet peak moves o
 * twice as far as h in its plane and 2·|cos θ| as far across it, so the in-plane width is
 * kept and the across width scales with |cos θ| (spec's over the donor's). The donor's
 * axes go to spec's nearer ones by azimuth (at the pole: the surface's x and y). 0, 1 (no
 * donor) or GN_ENOMEM. */
static int donor_widths(ip_donor_fn fn, void *ctx, const double spec[3], double wd[2])
{
    ip_donor dn;
    int rc = fn(ctx, &dn);
    if (rc)
        return rc;
    double ct = fabs(spec[2]), cd = fmax(fabs(dn.spec[2]), 0.05);
    double win = dn.bx, wout = dn.by / cd, ht[2], hd[2];
    horiz(spec, ht);
    horiz(dn.spec, hd);
    if (fabs(ht[0] * hd[0] + ht[1] * hd[1]) >= M_SQRT1_2)
        wd[0] = win, wd[1] = wout * ct;
    else
        wd[0] = wout, wd[1] = win * ct;
    return 0;
}

int gn_ip_fill_hole(const double spec[3], double (**po)[3], double **py, double **pw, size_t *pn,
                    size_t *added, int nthreads, double rgraze, ip_donor_fn donor, void *donor_ctx,
                    int *borrowed)
{
    *added = 0;
    *borrowed = 0;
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
    gn_ip_peak_basis(spec, e1, e2);
    double rout = rh + fmax(6 * IP_DEG, rh);
    /* beyond the data's edge (the most grazing sampled |cos θo|, zedge) the model also
     * fills out to rfill from the peak, on the peak's side of the surface */
    double rfill = rgraze > rout ? rgraze : rout, zedge = 1, side = spec[2] >= 0 ? 1 : -1;
    for (size_t s = 0; s < n; s++)
        if (fabs(o[s][2]) < zedge)
            zedge = fabs(o[s][2]);
    /* the ring of shoulders: tangent-plane coordinates; the first m within rout are the
     * fit's, then up to mall within rfill for the gap test */
    size_t m = 0, mall;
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
    mall = m;
    for (size_t s = 0; s < n && rfill > rout; s++) {
        double d = gn_ip_dot(o[s], spec);
        if (d >= cos(rout) || d < cos(rfill) || !isfinite(y[s]))
            continue;
        xs[mall] = gn_ip_dot(o[s], e1) / d, ys[mall] = gn_ip_dot(o[s], e2) / d, mall++;
    }
    /* the local model supplies samples on rings of spacing ST out to rout wherever no
     * measured sample lies within GAP: the hole itself and the empty sectors a scan's
     * peak patch can leave around it (goniod's, off the true peak). No such place: the
     * model would supply nothing, so it is not fitted. */
    const double ST = 0.3 * IP_DEG, GAP = 0.6 * IP_DEG;
    int nr = (int)ceil(rout / ST);
    double dr = rout / nr, tg2 = tan(GAP) * tan(GAP);
    int nrf = rfill > rout ? (int)ceil(rfill / dr) : nr;
    /* the edge samples, copied before the arrays move */
    edge eg = {NULL, NULL, 0, cos(GRAZE_ZMAX), NULL, NULL, 0, 0, 0, NULL};
    if (rfill > rout) {
        double zb = cos(acos(zedge) - EDGE_BAND);
        eg.o = malloc(n * sizeof *eg.o);
        eg.y = malloc(n * sizeof *eg.y);
        if (!eg.o || !eg.y) {
            edge_free(&eg);
            free(xs), free(ys), free(vs), free(ws);
            return GN_ENOMEM;
        }
        for (size_t s = 0; s < n; s++)
            if (isfinite(y[s]) && fabs(o[s][2]) <= zb && side * o[s][2] > 0) {
                memcpy(eg.o[eg.n], o[s], sizeof eg.o[0]);
                eg.y[eg.n++] = y[s];
            }
        if (edge_index(&eg) || !(eg.mark = calloc(eg.n ? eg.n : 1, 1))) {
            edge_free(&eg);
            free(xs), free(ys), free(vs), free(ws);
            return GN_ENOMEM;
        }
    }
    sgrid gr;
    if (sgrid_build(&gr, xs, ys, mall, tan(GAP), tan(rfill))) {
        edge_free(&eg);
        free(xs), free(ys), free(vs), free(ws);
        return GN_ENOMEM;
    }
    size_t cap = 0, gaps = 0;
    for (int k = 0; k < nrf; k++) {
        double r = (k + 0.5) * dr;
        int na = (int)ceil(2 * IP_PI * sin(r) / dr);
        na = na < 6 ? 6 : na;
        cap += (size_t)na;
        for (int j = 0; j < na && m >= 8; j++) {
            double ph = 2 * IP_PI * (j + 0.5 * (k & 1)) / na;
            gaps += fill_here(&eg, spec, e1, e2, r, ph, k < nr, side) &&
                    !near_any(&gr, xs, ys, tan(r) * cos(ph), tan(r) * sin(ph), tg2);
        }
    }
    if (gaps == 0) {
        edge_free(&eg);
        sgrid_free(&gr);
        free(xs), free(ys), free(vs), free(ws);
        return 0;
    }
    /* the top need not sit at the hole's centre (a transmission peak's direction comes
     * from the data, a scan's peak patch from the planned η): centres on a grid of
     * NO × NO offsets within half the hole's radius; one job per offset */
    ip_peak pk;
    int frc = gn_ip_peak_fit(xs, ys, vs, ws, m, rh, NULL, nthreads, &pk);
    if (frc == 0 && pk.floor && donor) {
        /* the widths sit at the hole's radius: the peak may be narrower than the hole.
         * An incidence that sees its peak lends its widths (mapped to this one) */
        double wd[2];
        ip_peak pd;
        int drc = donor_widths(donor, donor_ctx, spec, wd);
        if (drc == 0)
            drc = gn_ip_peak_fit(xs, ys, vs, ws, m, rh, wd, nthreads, &pd);
        if (drc == GN_ENOMEM)
            frc = GN_ENOMEM;
        else if (drc == 0 && pd.sse <= DONOR_SSE * pk.sse) {
            pk = pd;
            *borrowed = 1;
        }
    }
    if (frc) {
        edge_free(&eg);
        sgrid_free(&gr);
        free(xs), free(ys), free(vs), free(ws);
        return frc == GN_ENOMEM ? GN_ENOMEM : 0;
    }
    double ba = pk.a, bc = pk.c, bbx = pk.bx, bby = pk.by, box = pk.ox, boy = pk.oy;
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
        edge_free(&eg);
        sgrid_free(&gr);
        free(xs), free(ys), free(vs), free(ws);
        return GN_ENOMEM;
    }
    size_t np = 0;
    for (int k = 0; k < nrf; k++) {
        double r0 = k * dr, r1 = (k + 1) * dr, r = 0.5 * (r0 + r1);
        int na = (int)ceil(2 * IP_PI * sin(r) / dr);
        na = na < 6 ? 6 : na;
        double wk = 2 * IP_PI * (cos(r0) - cos(r1)) / na;
        for (int j = 0; j < na; j++) {
            double ph = 2 * IP_PI * (j + 0.5 * (k & 1)) / na;
            double x = tan(r) * cos(ph), yy = tan(r) * sin(ph);
            if (!fill_here(&eg, spec, e1, e2, r, ph, k < nr, side) ||
                near_any(&gr, xs, ys, x, yy, tg2))
                continue;
            double *d = o[n];
            for (int q = 0; q < 3; q++)
                d[q] = cos(r) * spec[q] + sin(r) * (cos(ph) * e1[q] + sin(ph) * e2[q]);
            double u = (x - box) / bbx, v = (yy - boy) / bby;
            double q2 = 1 + u * u + v * v;
            y[n] = k < nr ? ba / (q2 * q2) + bc : edge_value(&eg, d);
            w[n] = wk;
            n++, np++;
        }
    }
    edge_free(&eg);
    sgrid_free(&gr);
    free(xs), free(ys), free(vs), free(ws);
    *pn = n;
    *added = np;
    return 0;
}
