/* reach.c — what the instrument can and cannot measure or move through: the shadow cone
 * around the incident beam, the grazing limit, the sample-support column and configured
 * collision zones, checked at a point and along a straight joint-space path. The scan
 * planner uses the same functions, so plans never contain what the simulator refuses. */
#include "instrument_int.h"

#include <math.h>

#define DEG (M_PI / 180.0)

/* Angle (deg) between the head direction and a lab unit vector. */
static double head_angle_to(const double ax[GN_NAXES], const double u[3])
{
    double a = ax[GN_AX_DET1] * DEG, el = ax[GN_AX_DET2] * DEG;
    double d[3] = {cos(el) * cos(a), cos(el) * sin(a), sin(el)};
    double c = d[0] * u[0] + d[1] * u[1] + d[2] * u[2];
    return acos(fmax(-1.0, fmin(1.0, c))) / DEG;
}

static double wrap360(double a)
{
    a = fmod(a, 360.0);
    return a < 0 ? a + 360.0 : a;
}

/* The physical obstacles only: column and zones (these block motion), each grown by
 * margin degrees. No trigonometry: the angle to straight down is 90° + elevation, so the
 * column is an elevation test. */
static int obstacle(const gn_reach_cfg *r, const double ax[GN_NAXES], double margin)
{
    if (r->column_cone > 0 && ax[GN_AX_DET2] < -90.0 + r->column_cone + margin)
        return GN_REACH_COLUMN;
    double az = wrap360(ax[GN_AX_DET1]), el = ax[GN_AX_DET2];
    for (int k = 0; k < r->nzones; k++) {
        const gn_zone *z = &r->zones[k];
        if (az >= z->az_lo - margin && az <= z->az_hi + margin && el >= z->el_lo - margin &&
            el <= z->el_hi + margin)
            return GN_REACH_ZONE;
    }
    return GN_REACH_OK;
}

int gn_reach(const gn_reach_cfg *r, const double ax[GN_NAXES])
{
    /* Planning keeps GN_PLAN_MARGIN away from obstacles: the instrument (and the
     * simulator, which checks exactly) never meets one through rounding or interpolation. */
    int o = obstacle(r, ax, GN_PLAN_MARGIN);
    if (o)
        return o;
    static const double lamp[3] = {1, 0, 0};
    if (head_angle_to(ax, lamp) < r->shadow_cone)
        return GN_REACH_SHADOW;
    gn_angles g;
    gn_geom_to_sample(ax, &g);
    if (g.theta_o > r->max_theta_o && g.theta_o < 180.0 - r->max_theta_o)
        return GN_REACH_GRAZING;
    return GN_REACH_OK;
}

void gn_insti_reach_hint_init(gn_insti_reach_hint *f, const gn_reach_cfg *r)
{
    f->r = r;
    f->cos_cone = cos(r->shadow_cone * DEG);
}

int gn_insti_reach_hinted(const gn_insti_reach_hint *f, const double ax[GN_NAXES], const double d[3],
                         double theta_o)
{
    const gn_reach_cfg *r = f->r;
    int o = obstacle(r, ax, GN_PLAN_MARGIN);
    if (o)
        return o;
    /* Shadow: angle to the lamp (+x) < cone ⟺ d[0] > cos(cone); acos has slope ≤ −1, so a
     * 1e-9 margin in the cosine is ≥ 1e-9 rad in angle, far above the ~1e-15 by which
     * gn_sim_reach's cos(el)·cos(az) differs from d[0]. A cone ≤ 0 never shades. */
    if (r->shadow_cone > 0) {
        if (d[0] > f->cos_cone + 1e-9)
            return GN_REACH_SHADOW;
        if (!(d[0] < f->cos_cone - 1e-9))
            return gn_reach(r, ax);
    }
    double lo = r->max_theta_o, hi = 180.0 - r->max_theta_o;
    if (!(fabs(theta_o - lo) > 1e-6 && fabs(theta_o - hi) > 1e-6))
        return gn_reach(r, ax);
    return theta_o > lo && theta_o < hi ? GN_REACH_GRAZING : GN_REACH_OK;
}

int gn_path_check(const gn_reach_cfg *r, const double a[GN_NAXES],
                      const double b[GN_NAXES], double *where)
{
    /* Steps of at most 0.25° on any axis: finer than any zone (≥ 0.5°) or cone. */
    double span = 0;
    for (int k = 0; k < GN_NAXES; k++)
        span = fmax(span, fabs(b[k] - a[k]));
    int n = (int)ceil(span / 0.25);
    if (n < 1)
        n = 1;
    for (int s = 0; s <= n; s++) {
        double f = (double)s / n, p[GN_NAXES];
        for (int k = 0; k < GN_NAXES; k++)
            p[k] = a[k] + f * (b[k] - a[k]);
        int o = obstacle(r, p, 0);
        if (o) {
            if (where)
                *where = f;
            return o;
        }
    }
    if (where)
        *where = 1;
    return GN_REACH_OK;
}

const char *gn_reach_name(int code)
{
    switch (code) {
    case GN_REACH_OK: return "reachable";
    case GN_REACH_SHADOW: return "shadow cone";
    case GN_REACH_GRAZING: return "beyond grazing limit";
    case GN_REACH_COLUMN: return "sample-support column";
    case GN_REACH_ZONE: return "collision zone";
    default: return "unknown";
    }
}
