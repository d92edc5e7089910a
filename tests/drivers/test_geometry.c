/* test_geometry.c — the axis ↔ sample-frame mapping: round trips over random directions
 * on both sides, the incident direction equals the sample axes, an independent vector
 * construction (rotation matrices written out here) agrees, and the singular places
 * (normal incidence, head straight up or down) give finite, consistent answers. */
#include "check.h"
#include "instrument.h"

#include <math.h>

#define DEG (M_PI / 180.0)

static double angdiff(double a, double b)
{
    double d = fmod(fabs(a - b), 360.0);
    return d > 180 ? 360 - d : d;
}

/* Angle between two directions given as pab-opto (θ, φ), degrees. */
static double sep(double t1, double p1, double t2, double p2)
{
    double a[3] = {sin(t1 * DEG) * cos(p1 * DEG), sin(t1 * DEG) * sin(p1 * DEG), cos(t1 * DEG)};
    double b[3] = {sin(t2 * DEG) * cos(p2 * DEG), sin(t2 * DEG) * sin(p2 * DEG), cos(t2 * DEG)};
    double c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double x[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    return atan2(sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), c) / DEG; /* exact near 0 */
}

static unsigned long long rng = 88172645463325252ull;
static double urand(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* Independent model: lab = Rz(θs) · [sample frame basis at θs = 0] · Rz_sample(−φs)...
 * written as explicit products: sample normal after rotating the sample by θs about
 * the vertical axis, and the in-plane rotation about that normal (Rodrigues). */
static void rodrigues(const double k[3], double ang, const double v[3], double out[3])
{
    double c = cos(ang), s = sin(ang), d = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    double x[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2],
                   k[0] * v[1] - k[1] * v[0]};
    for (int j = 0; j < 3; j++)
        out[j] = v[j] * c + x[j] * s + k[j] * d * (1 - c);
}

int main(void)
{
    /* The incident direction is the sample axes, for any head position. */
    for (int n = 0; n < 2000; n++) {
        double ax[4] = {urand() * 180, urand() * 720 - 360, urand() * 360, urand() * 180 - 90};
        gn_angles g;
        gn_geom_to_sample(ax, &g);
        CHECK_NEAR(g.theta_i, ax[0], 0, 1e-9);
        if (ax[0] > 1e-6 && ax[0] < 180 - 1e-6)
            CHECK(angdiff(g.phi_i, ax[1]) < 1e-9);
        CHECK(g.theta_o >= 0 && g.theta_o <= 180 && g.phi_o >= 0 && g.phi_o < 360);
    }
    /* Round trip sample → axes → sample over random directions (front and back). */
    int worst_ok = 1;
    for (int n = 0; n < 20000; n++) {
        gn_angles a = {urand() * 180, urand() * 360, urand() * 180, urand() * 360};
        double ax[4];
        CHECK(gn_geom_to_axes(&a, 123.0, ax) == 0);
        CHECK(ax[GN_AX_DET1] >= 0 && ax[GN_AX_DET1] < 360);
        CHECK(ax[GN_AX_DET2] >= -90 && ax[GN_AX_DET2] <= 90);
        gn_angles b;
        gn_geom_to_sample(ax, &b);
        if (sep(a.theta_o, a.phi_o, b.theta_o, b.phi_o) > 1e-8)
            worst_ok = 0;
    }
    CHECK(worst_ok);

    /* Independent construction: lamp at +x, sample normal Rz(θs)·(1,0,0); the sample's
     * x axis at φs = 0 points toward the lamp side; φs rotates the sample by +φs about
     * its normal, so a direction fixed in the lab appears at φ − φs... which is why the
     * lamp then sits at φi = φs: the sample frame turns by −φs (see geometry.c). */
    for (int n = 0; n < 2000; n++) {
        double ts = urand() * 170 + 5, ps = urand() * 360, az = urand() * 360,
               el = urand() * 170 - 85;
        double z[3] = {cos(ts * DEG), sin(ts * DEG), 0};
        double x0[3] = {sin(ts * DEG), -cos(ts * DEG), 0};
        double xs[3];
        rodrigues(z, ps * DEG, x0, xs); /* x_s = x0 turned by +φs... */
        double ys[3] = {z[1] * xs[2] - z[2] * xs[1], z[2] * xs[0] - z[0] * xs[2],
                        z[0] * xs[1] - z[1] * xs[0]};
        double d[3] = {cos(el * DEG) * cos(az * DEG), cos(el * DEG) * sin(az * DEG),
                       sin(el * DEG)};
        double o[3] = {d[0] * xs[0] + d[1] * xs[1] + d[2] * xs[2],
                       d[0] * ys[0] + d[1] * ys[1] + d[2] * ys[2],
                       d[0] * z[0] + d[1] * z[1] + d[2] * z[2]};
        double lamp[3] = {xs[0], ys[0], z[0]};
        double tho = atan2(hypot(o[0], o[1]), o[2]) / DEG, pho = atan2(o[1], o[0]) / DEG;
        double thl = atan2(hypot(lamp[0], lamp[1]), lamp[2]) / DEG,
               phl = atan2(lamp[1], lamp[0]) / DEG;
        double ax[4] = {ts, ps, az, el};
        gn_angles g;
        gn_geom_to_sample(ax, &g);
        /* Same separation between head and lamp in both models (frame-independent),
         * and the same θ's (angles to the normal). */
        CHECK_NEAR(g.theta_o, tho, 0, 1e-9);
        CHECK_NEAR(g.theta_i, thl, 0, 1e-9);
        CHECK_NEAR(sep(g.theta_i, g.phi_i, g.theta_o, g.phi_o), sep(thl, phl, tho, pho), 0,
                   1e-8);
        CHECK_NEAR(gn_geom_beam_angle(ax), sep(thl, phl, tho, pho), 0, 1e-7);
    }

    /* Normal incidence: head on the normal reads θo = 0; the mirror of θi=30 φi=0 is
     * θo = 30, φo = 180 and lies in the horizontal plane of incidence. */
    gn_angles m = {30, 0, 30, 180};
    double ax[4];
    gn_geom_to_axes(&m, 0, ax);
    CHECK_NEAR(ax[GN_AX_DET2], 0, 0, 1e-9);
    CHECK_NEAR(ax[GN_AX_DET1], 60, 0, 1e-9); /* 2θi from the lamp */
    CHECK_NEAR(gn_geom_beam_angle(ax), 60, 0, 1e-9);
    gn_angles retro = {40, 0, 40, 0};
    gn_geom_to_axes(&retro, 0, ax);
    CHECK_NEAR(gn_geom_beam_angle(ax), 0, 0, 1e-6);

    /* Head straight up: the azimuth is kept from the previous position. */
    gn_angles up = {0, 0, 90, 270}; /* at θs=0 the sample's −y is lab up... */
    gn_geom_to_axes(&up, 77.0, ax);
    CHECK(isfinite(ax[GN_AX_DET1]) && isfinite(ax[GN_AX_DET2]));
    if (fabs(fabs(ax[GN_AX_DET2]) - 90) < 1e-6)
        CHECK_NEAR(ax[GN_AX_DET1], 77.0, 0, 1e-12);
    gn_geom_to_sample(ax, &m);
    CHECK(sep(m.theta_o, m.phi_o, 90, 270) < 1e-6);
    return check_done("test_geometry");
}
