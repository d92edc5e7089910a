/* beamscan.c — the reference step: the unscattered beam scanned by the detector, so that
 * its integral over solid angle is the incident power as the detector sees it (P·R·Ω_det,
 * BME's definition; DESIGN.md §3, notes/pgii.md §5). The sample turns edge-on to the beam
 * (sample_theta = 90°, the holder's open position) and the head streams rows of constant
 * elevation across the beam's direction (azimuth 180°, elevation 0), boustrophedon, from
 * the lowest row to the highest; the rows' readings go to the reference stream. The same
 * geometry gives the compiler its time estimate. */
#include "daemon_int.h"

#include <math.h>
#include <stdlib.h>

#define BEAM_AZ 180.0 /* the head azimuth of the unscattered beam (lamp at 0) */
#define EDGE_ON 90.0  /* sample_theta with the sample edge-on: the beam passes */

/* Points per row (and rows): ±radius at step, always odd, centred on the beam. */
static size_t row_points(const gn_beam_scan *b)
{
    return 2 * (size_t)floor(b->radius / b->step + 1e-9) + 1;
}

/* Waypoints of row k (direction alternating), sample axes held at (EDGE_ON, phi). */
static void row_way(const gn_beam_scan *b, size_t k, double phi, double (*way)[GN_NAXES])
{
    size_t n = row_points(b);
    double half = (double)(n / 2) * b->step;
    double el = -half + (double)k * b->step;
    for (size_t j = 0; j < n; j++) {
        size_t jj = k % 2 ? n - 1 - j : j;
        way[j][GN_AX_SAMPLE_THETA] = EDGE_ON;
        way[j][GN_AX_SAMPLE_PHI] = phi;
        way[j][GN_AX_DET1] = BEAM_AZ - half + (double)jj * b->step;
        way[j][GN_AX_DET2] = el;
    }
}

typedef struct ref_ctx {
    const gn_exec_sink *sink;
} ref_ctx;

static int on_row(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    ref_ctx *rc = ctx;
    if (rc->sink->stop && rc->sink->stop(rc->sink->ctx))
        return gn_err_set(e, GN_ECANCELED, "step interrupted");
    return rc->sink->reference ? rc->sink->reference(rc->sink->ctx, r, n, e) : 0;
}

int gn_exec_beam_scan(gn_instr *in, const gn_instr_model *instr, const gn_plan *p,
                      const gn_exec_sink *sink, gn_err *e)
{
    const gn_beam_scan *b = &p->beam;
    size_t n = row_points(b);
    double(*way)[GN_NAXES] = malloc(n * sizeof *way);
    if (!way)
        return gn_err_set(e, GN_ENOMEM, "reference: out of memory");
    double phi = in->last[GN_AX_SAMPLE_PHI];
    int rc = gn_shutter_open(&in->shutter, 1, e);
    row_way(b, 0, phi, way);
    if (!rc)
        rc = gn_goto(in, &instr->reach, way[0], e);
    ref_ctx cx = {sink};
    for (size_t k = 0; k < n && !rc; k++) {
        if (sink->stop && sink->stop(sink->ctx)) {
            rc = gn_err_set(e, GN_ECANCELED, "step interrupted");
            break;
        }
        row_way(b, k, phi, way);
        rc = gn_instr_track(in, (const double(*)[GN_NAXES])way, n, b->dwell, on_row, &cx, e);
    }
    free(way);
    return rc;
}

double gn_beam_scan_time(const gn_plan *p, const gn_instr_model *instr, const double from[GN_NAXES],
                         double end[GN_NAXES])
{
    const gn_beam_scan *b = &p->beam;
    size_t n = row_points(b);
    double(*way)[GN_NAXES] = malloc(n * sizeof *way);
    if (!way)
        return NAN;
    row_way(b, 0, from[GN_AX_SAMPLE_PHI], way);
    int blocked;
    double t = gn_route_time(instr, from, way[0], &blocked);
    double last[GN_NAXES];
    for (size_t k = 0; k < n; k++) {
        row_way(b, k, from[GN_AX_SAMPLE_PHI], way);
        if (k)
            t += gn_scan_move_time(instr->axis, last, way[0]);
        t += (double)(n - 1) * b->dwell + 1.0 / fmax(1.0, p->detector.rate_hz);
        for (int j = 0; j < GN_NAXES; j++)
            last[j] = way[n - 1][j];
    }
    for (int j = 0; j < GN_NAXES; j++)
        end[j] = last[j];
    free(way);
    return t;
}
