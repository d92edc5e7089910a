/* beam.c — the incident power from the reference beam scans. The sample is edge-on, out
 * of the beam; the head scans the unscattered beam (centred at a = 180°, e = 0°) in rows
 * of constant elevation e (ax4), streaming along the azimuth a (ax3), rows in increasing e.
 *
 * Reading the reference samples in stored order: a new row starts where ax4 moves by more
 * than ROW_TOL from the row's first elevation; a new scan where a row's elevation is lower
 * than the previous row's, or after a gap of more than 60 s between reads. A scan's
 * integral I = ∫∫ (v − dark(t, g)) cos e da de (radians): trapezoid along each row over
 * its a positions (sorted), then trapezoid across the rows in e. Its variance is that of
 * the same linear combination of independent reads (norm_read_var per read). Its time is
 * the mean time of its reads, its monitor value the mean of the reads' monitor values (the
 * monitor stream interpolated where a read has none). A scan with fewer than two rows or
 * a non-positive integral is not a measurement of the beam and is dropped. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

#define ROW_TOL 1e-2  /* degrees of elevation within one row */
#define SCAN_GAP 60.0 /* seconds between reads that end a scan */
#define DEG (M_PI / 180)

typedef struct bpt {
    double a, y, var;
} bpt;

static int cmp_a(const void *p, const void *q)
{
    double x = ((const bpt *)p)->a, y = ((const bpt *)q)->a;
    return (x > y) - (x < y);
}

/* Row integral ∫ y cos e da over the points of one row, and its variance. */
static void row_integral(bpt *p, size_t n, double e, double *ri, double *rv)
{
    qsort(p, n, sizeof *p, cmp_a);
    double s = 0, v = 0, c = cos(e * DEG);
    for (size_t j = 0; j < n; j++) {
        double lo = j > 0 ? p[j].a - p[j - 1].a : 0;
        double hi = j + 1 < n ? p[j + 1].a - p[j].a : 0;
        double w = 0.5 * (lo + hi) * DEG * c;
        s += w * p[j].y;
        v += w * w * p[j].var;
    }
    *ri = s;
    *rv = v;
}

/* Rows of one scan: integral R_r and variance V_r at elevation e_r. */
typedef struct row_rec {
    double e, r, v;
} row_rec;

typedef struct beam_ctx {
    gn_norm_cal *c;
    bpt *pts;
    size_t npts, cap;
    double row_e, row_esum;
    row_rec *rows;
    size_t nrows, rcap;
    double tsum, msum, last_t;
    size_t n, nm;
    int dropped;
} beam_ctx;

static int close_row(beam_ctx *b)
{
    if (b->npts == 0)
        return 0;
    if (b->nrows == b->rcap) {
        size_t cap = b->rcap ? 2 * b->rcap : 64;
        row_rec *r = realloc(b->rows, cap * sizeof *r);
        if (!r)
            return GN_ENOMEM;
        b->rows = r;
        b->rcap = cap;
    }
    row_rec *r = &b->rows[b->nrows++];
    r->e = b->row_esum / (double)b->npts;
    row_integral(b->pts, b->npts, r->e, &r->r, &r->v);
    b->npts = 0;
    b->row_esum = 0;
    return 0;
}

static int close_scan(beam_ctx *b)
{
    int rc = close_row(b);
    if (rc || b->n == 0)
        return rc;
    double I = 0, V = 0;
    for (size_t r = 0; r < b->nrows; r++) {
        double lo = r > 0 ? b->rows[r].e - b->rows[r - 1].e : 0;
        double hi = r + 1 < b->nrows ? b->rows[r + 1].e - b->rows[r].e : 0;
        double u = 0.5 * (lo + hi) * DEG;
        I += u * b->rows[r].r;
        V += u * u * b->rows[r].v;
    }
    double t = b->tsum / (double)b->n;
    double m = b->nm == b->n ? b->msum / (double)b->n : NAN;
    if (b->nrows >= 2 && I > 0) {
        /* I and m apart: the monitor mode is decided once all scans are in */
        if (norm_series_push(&b->c->ref, t, I, sqrt(V) / I) ||
            norm_series_push(&b->c->ref_m, t, m, 0))
            return GN_ENOMEM;
    } else {
        b->dropped++;
    }
    b->nrows = 0;
    b->n = b->nm = 0;
    b->tsum = b->msum = 0;
    return 0;
}

int norm_beams_build(gn_norm_cal *c, const norm_samples *ref, gn_err *e)
{
    beam_ctx b = {.c = c};
    int rc = 0;
    int64_t missing = 0;
    int missing_gain = -1;
    for (size_t k = 0; k < ref->n && !rc; k++) {
        const gn_sample *x = &ref->x[k];
        if (isnan(x->t) || isnan(x->ax[2]) || isnan(x->ax[3]) || !isfinite(x->v[0]))
            continue;
        double d, sd;
        if (!norm_dark_at(c, x->gain, x->t, &d, &sd)) {
            if (missing_gain < 0)
                missing_gain = x->gain;
            missing += x->gain == missing_gain;
            continue;
        }
        double el = x->ax[3];
        int new_scan = b.n > 0 && x->t - b.last_t > SCAN_GAP;
        int new_row = b.npts > 0 && fabs(el - b.row_e) > ROW_TOL;
        if (new_row && !new_scan) {
            double prev = b.row_esum / (double)b.npts;
            if (el < prev - ROW_TOL)
                new_scan = 1;
        }
        if (new_scan)
            rc = close_scan(&b);
        else if (new_row)
            rc = close_row(&b);
        if (rc)
            break;
        if (b.npts == 0)
            b.row_e = el;
        if (b.npts == b.cap) {
            size_t cap = b.cap ? 2 * b.cap : 1024;
            bpt *p = realloc(b.pts, cap * sizeof *p);
            if (!p) {
                rc = GN_ENOMEM;
                break;
            }
            b.pts = p;
            b.cap = cap;
        }
        double y = x->v[0] - d;
        double m = x->monitor;
        if (isnan(m) && c->mon.n > 0) {
            double ms;
            norm_series_at(&c->mon, x->t, &m, &ms, NULL);
        }
        b.pts[b.npts++] = (bpt){x->ax[2], y, norm_read_var(c, sd, y, x->integ)};
        b.row_esum += el;
        b.tsum += x->t;
        b.last_t = x->t;
        b.n++;
        if (isfinite(m)) {
            b.msum += m;
            b.nm++;
        }
    }
    if (!rc)
        rc = close_scan(&b);
    free(b.pts);
    free(b.rows);
    if (rc == GN_ENOMEM)
        return gn_err_set(e, rc, "run %lld: out of memory (references)", (long long)c->run);
    if (rc)
        return rc;
    if (missing)
        return gn_err_set(e, GN_ENOTFOUND,
                          "run %lld: no dark at gain range %d (%lld reference samples need it) "
                          "— the plan's darks must read every gain range it measures with",
                          (long long)c->run, missing_gain, (long long)missing);
    if (c->ref.n == 0)
        return gn_err_set(e, GN_ENOTFOUND,
                          "run %lld: no reference scan (beam)%s — the plan's reference cadence "
                          "must be > 0",
                          (long long)c->run,
                          b.dropped ? ": no reference read forms a usable "
                                      "beam scan"
                                    : "");
    return 0;
}
