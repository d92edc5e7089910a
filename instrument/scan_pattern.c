/* scan_pattern.c — what every scan of one pattern shares, whatever its incident direction:
 * the tracks' θo values and waypoint counts with the sines and cosines of their φo, and
 * the peak patch's rows with the tangents of their offsets. The plan compiler computes
 * it once for all its scans (scan.c builds each scan from it), and counts the candidate
 * directions before allocating anything (the compiled-size limits). */
#include "instrument_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (M_PI / 180.0)

int gn_insti_scan_cfg_check(const gn_scan_cfg *c, gn_err *e)
{
    if (!(c->track_step > 0) || !(c->along_step > 0) || !(c->rate_hz > 0) ||
        (c->peak && (!(c->peak_step > 0) || !(c->peak_radius > 0))))
        return gn_err_set(e, GN_EINVAL, "scan: steps, peak radius and rate must be > 0");
    return 0;
}

/* The loops below are the scan builder's, value for value: θ of each track by repeated
 * addition, m points on it; rows of the patch and their point counts. */
static int track_points(const gn_scan_cfg *c, double th)
{
    double m = ceil(360.0 * sin(th * DEG) / c->along_step);
    return m < 1 ? 1 : (int)m;
}

static int row_points(const gn_scan_cfg *c, int r, double *y, double *half)
{
    double R = c->peak_radius, h = c->peak_step;
    *y = -R + r * h;
    *half = sqrt(fmax(0, R * R - *y * *y));
    return (int)floor(2 * *half / h + 1e-9) + 1;
}

static int patch_rows(const gn_scan_cfg *c)
{
    return (int)floor(2 * c->peak_radius / c->peak_step + 1e-9) + 1;
}

double gn_scan_points(const gn_scan_cfg *c, const gn_instr_model *sim)
{
    if (gn_insti_scan_cfg_check(c, NULL))
        return NAN;
    double n = 0;
    for (double th = c->theta_first; th <= sim->reach.max_theta_o + 1e-9; th += c->track_step)
        n += fmax(1, ceil(360.0 * sin(th * DEG) / c->along_step));
    if (c->peak) {
        double R = c->peak_radius, h = c->peak_step;
        double rows = floor(2 * R / h + 1e-9) + 1;
        if (rows > 1e7) /* the patch alone: more than (rows)² / 2 points, enough to refuse */
            return n + rows * rows / 2;
        for (int r = 0; r < (int)rows; r++) {
            double y, half;
            n += row_points(c, r, &y, &half);
        }
    }
    return n;
}

void gn_scan_pattern_free(gn_scan_pattern *p)
{
    if (!p)
        return;
    free(p->track);
    free(p->trig);
    free(p->row);
    free(p->tx);
    free(p);
}

int gn_scan_pattern_new(gn_scan_pattern **out, const gn_scan_cfg *c, const gn_instr_model *sim,
                        gn_err *e)
{
    *out = NULL;
    int rc = gn_insti_scan_cfg_check(c, e);
    if (rc)
        return rc;
    gn_scan_pattern *p = calloc(1, sizeof *p);
    if (!p)
        return gn_err_set(e, GN_ENOMEM, "scan: out of memory");
    size_t ntr = 0, npt = 0;
    for (double th = c->theta_first; th <= sim->reach.max_theta_o + 1e-9; th += c->track_step)
        ntr++, npt += (size_t)track_points(c, th);
    p->track = malloc((ntr ? ntr : 1) * sizeof *p->track);
    p->trig = malloc((npt ? npt : 1) * sizeof *p->trig);
    p->peak = c->peak;
    size_t nrow = c->peak ? (size_t)patch_rows(c) : 0, nq = 0;
    for (size_t r = 0; r < nrow; r++) {
        double y, half;
        nq += (size_t)row_points(c, (int)r, &y, &half);
    }
    p->row = malloc((nrow ? nrow : 1) * sizeof *p->row);
    p->tx = malloc((nq ? nq : 1) * sizeof *p->tx);
    if (!p->track || !p->trig || !p->row || !p->tx) {
        gn_scan_pattern_free(p);
        return gn_err_set(e, GN_ENOMEM, "scan: out of memory (%zu directions)", npt + nq);
    }
    size_t k = 0;
    for (double th = c->theta_first; th <= sim->reach.max_theta_o + 1e-9; th += c->track_step) {
        int m = track_points(c, th);
        p->track[p->ntrack++] = (gn_insti_ptrack){th, m, k};
        for (int j = 0; j < m; j++, k++) {
            double phi_o = 360.0 * j / m;
            p->trig[k][0] = sin(phi_o * DEG);
            p->trig[k][1] = cos(phi_o * DEG);
        }
    }
    k = 0;
    for (size_t r = 0; r < nrow; r++) {
        gn_insti_prow *w = &p->row[p->nrow++];
        w->npts = row_points(c, (int)r, &w->y, &w->half);
        w->ty = tan(w->y * DEG);
        w->first = k;
        for (int q = 0; q < w->npts; q++, k++)
            p->tx[k] = tan((-w->half + q * c->peak_step) * DEG);
    }
    p->npoints = npt + nq;
    *out = p;
    return 0;
}
