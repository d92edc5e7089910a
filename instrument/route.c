/* route.c — obstacle-free point-to-point moves. A move is safe under any relative timing
 * of the axes when the whole box spanned by its start and end in (head azimuth, head
 * elevation) is free of the column and every collision zone: each axis moves
 * monotonically, so the head stays inside that box. Otherwise the head turns one corner
 * (azimuth then elevation, or the reverse), or two: over a safe elevation or round by a
 * safe azimuth. The plan compiler
 * times these routes, the sequencer and `gonio sim` drive them. */
#include "instrument_int.h"

#include <math.h>
#include <string.h>

/* Elevations tried for the detour, in order. */
static const double safe_el[] = {45.0, -45.0, 75.0, 20.0, -20.0};

int gn_box_free(const gn_reach_cfg *r, const double a[GN_NAXES],
                    const double b[GN_NAXES])
{
    const double m = GN_PLAN_MARGIN;
    /* Plain comparisons rather than fmin/fmax calls (axis positions are never NaN). */
    double a1 = a[GN_AX_DET1], b1 = b[GN_AX_DET1], a2 = a[GN_AX_DET2], b2 = b[GN_AX_DET2];
    double az0 = (a1 < b1 ? a1 : b1) - m, az1 = (a1 > b1 ? a1 : b1) + m;
    double el0 = (a2 < b2 ? a2 : b2) - m, el1 = (a2 > b2 ? a2 : b2) + m;
    /* Angle to straight down < column_cone  ⟺  elevation < −90° + column_cone. */
    if (r->column_cone > 0 && el0 < -90.0 + r->column_cone)
        return 0;
    for (int k = 0; k < r->nzones; k++) {
        const gn_zone *z = &r->zones[k];
        /* Joint azimuth may leave [0, 360) by whole turns: test every image of the zone. */
        for (int turn = -1; turn <= 1; turn++) {
            double lo = z->az_lo + 360.0 * turn, hi = z->az_hi + 360.0 * turn;
            if (az1 >= lo && az0 <= hi && el1 >= z->el_lo && el0 <= z->el_hi)
                return 0;
        }
    }
    return 1;
}

/* Is the chain a → via[0..n) → b free, leg by leg? */
static int chain_free(const gn_reach_cfg *r, const double *a, double via[2][GN_NAXES], int n,
                      const double *b)
{
    const double *p = a;
    for (int k = 0; k < n; k++) {
        if (!gn_box_free(r, p, via[k]))
            return 0;
        p = via[k];
    }
    return gn_box_free(r, p, b);
}

int gn_route(const gn_reach_cfg *r, const double a[GN_NAXES], const double b[GN_NAXES],
                 double via[2][GN_NAXES], int *nvia)
{
    *nvia = 0;
    if (gn_box_free(r, a, b))
        return 0;
    /* One corner: azimuth first, or elevation first. The sample axes move on the first leg. */
    for (int order = 0; order < 2; order++) {
        memcpy(via[0], b, sizeof via[0]);
        if (order == 0)
            via[0][GN_AX_DET2] = a[GN_AX_DET2];
        else
            via[0][GN_AX_DET1] = a[GN_AX_DET1];
        if (chain_free(r, a, via, 1, b)) {
            *nvia = 1;
            return 0;
        }
    }
    /* Two corners: over a safe elevation, or round by a safe azimuth. */
    static const double safe_az[] = {180.0, 90.0, 270.0, 20.0, 340.0};
    for (size_t k = 0; k < sizeof safe_el / sizeof safe_el[0]; k++) {
        memcpy(via[0], a, sizeof via[0]);
        memcpy(via[1], b, sizeof via[1]);
        via[0][GN_AX_DET2] = via[1][GN_AX_DET2] = safe_el[k];
        if (chain_free(r, a, via, 2, b)) {
            *nvia = 2;
            return 0;
        }
    }
    for (size_t k = 0; k < sizeof safe_az / sizeof safe_az[0]; k++) {
        memcpy(via[0], a, sizeof via[0]);
        memcpy(via[1], b, sizeof via[1]);
        via[0][GN_AX_DET1] = via[1][GN_AX_DET1] = safe_az[k];
        if (chain_free(r, a, via, 2, b)) {
            *nvia = 2;
            return 0;
        }
    }
    return -1;
}

double gn_route_time(const gn_instr_model *c, const double a[GN_NAXES],
                         const double b[GN_NAXES], int *blocked)
{
    double via[2][GN_NAXES];
    int n;
    *blocked = gn_route(&c->reach, a, b, via, &n) != 0;
    double t = 0;
    const double *p = a;
    for (int k = 0; k < n; k++) {
        t += gn_scan_move_time(c->axis, p, via[k]);
        p = via[k];
    }
    return t + gn_scan_move_time(c->axis, p, b);
}

int gn_goto(gn_instr *in, const gn_reach_cfg *r, const double target[GN_NAXES],
                gn_err *e)
{
    double via[2][GN_NAXES];
    int n;
    if (gn_route(r, in->last, target, via, &n))
        return gn_err_set(e, GN_ERANGE,
                          "no collision-free route from det_axis1 %.3f det_axis2 %.3f to "
                          "det_axis1 %.3f det_axis2 %.3f",
                          in->last[GN_AX_DET1], in->last[GN_AX_DET2], target[GN_AX_DET1],
                          target[GN_AX_DET2]);
    int rc = 0;
    for (int k = 0; k < n && !rc; k++)
        rc = gn_instr_move(in, via[k], e);
    return rc ? rc : gn_instr_move(in, target, e);
}
