/* instrument_int.h — private to instrument/: the scan builder's reachability shortcut and
 * the scan pattern's layout. Names are gn_insti_*. */
#ifndef GN_INSTRUMENT_INT_H
#define GN_INSTRUMENT_INT_H

#include "instrument.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- reachability for the scan builder (reach.c) ---------------------------------- */

/* gn_sim_reach for axes computed from a known direction, without its trigonometry where
 * the answer is clear: d is the head's lab direction (unit) and theta_o the sample-frame
 * θo the axes were computed from (gn_geom_frame_to_axes). The shadow-cone and grazing
 * tests are decided from d and theta_o when they are farther than a safety margin (1e-9
 * in cos, 1e-6°, many orders above the round trip's rounding) from the boundary, else by
 * gn_reach itself: the result is always exactly gn_reach(r, ax). */
typedef struct gn_insti_reach_hint {
    const gn_reach_cfg *r;
    double cos_cone; /* cos(shadow_cone) */
} gn_insti_reach_hint;
void gn_insti_reach_hint_init(gn_insti_reach_hint *f, const gn_reach_cfg *r);
int gn_insti_reach_hinted(const gn_insti_reach_hint *f, const double ax[GN_NAXES], const double d[3],
                         double theta_o);

/* ---- scan patterns (scan_pattern.c) ------------------------------------------------- */

/* One track of constant θo: m points, their (sin φo, cos φo) at trig[first ..). */
typedef struct gn_insti_ptrack {
    double th;
    int m;
    size_t first;
} gn_insti_ptrack;

/* One row of the peak patch: offset y, half-width, npts points with tan(x) at tx[first ..). */
typedef struct gn_insti_prow {
    double y, half, ty;
    int npts;
    size_t first;
} gn_insti_prow;

struct gn_scan_pattern {
    gn_insti_ptrack *track;
    size_t ntrack;
    double (*trig)[2];
    gn_insti_prow *row;
    size_t nrow;
    double *tx;
    int peak;
    size_t npoints; /* candidate directions per scan */
};

/* The scan configuration's own checks (steps, radius and rate > 0); e may be NULL. */
int gn_insti_scan_cfg_check(const gn_scan_cfg *c, gn_err *e);

#endif
