/* geometry.c — the instrument's kinematic chain: axis angles (sample θ, sample φ, head
 * azimuth, head elevation) to sample-frame incident/outgoing directions and back.
 * Conventions in drivers.h; all angles in degrees, vectors in double. */
#include "instrument.h"

#include <math.h>

#define DEG (M_PI / 180.0)

const char *const gn_axis_names[GN_NAXES] = {"sample_theta", "sample_phi", "det_axis1",
                                             "det_axis2"};

/* The sample frame (x_s, y_s, z_s) in lab coordinates for sample axes (θs, φs):
 * z_s = (cos θs, sin θs, 0) is the front normal; at φs = 0, x0 = (sin θs, −cos θs, 0)
 * lies in the plane of incidence on the lamp's side and y0 = (0, 0, −1); the in-plane
 * rotation turns (x0, y0) by −φs so that the lamp appears at φi = φs. */
static void sample_frame(double ts, double ps, double x[3], double y[3], double z[3])
{
    double ct = cos(ts * DEG), st = sin(ts * DEG), cp = cos(ps * DEG), sp = sin(ps * DEG);
    double x0[3] = {st, -ct, 0}, y0[3] = {0, 0, -1};
    z[0] = ct, z[1] = st, z[2] = 0;
    for (int k = 0; k < 3; k++) {
        x[k] = cp * x0[k] - sp * y0[k];
        y[k] = sp * x0[k] + cp * y0[k];
    }
}

static void head_dir(double a, double el, double d[3])
{
    d[0] = cos(el * DEG) * cos(a * DEG);
    d[1] = cos(el * DEG) * sin(a * DEG);
    d[2] = sin(el * DEG);
}

/* θ, φ (degrees, φ in [0, 360)) of a unit vector given in a frame's components. */
static void angles_of(double vx, double vy, double vz, double *theta, double *phi)
{
    double r = hypot(vx, vy);
    *theta = atan2(r, vz) / DEG;
    double p = r > 0 ? atan2(vy, vx) / DEG : 0;
    if (p < 0)
        p += 360;
    if (p >= 360)
        p -= 360;
    *phi = p;
}

void gn_geom_vectors(const double ax[GN_NAXES], double i[3], double o[3])
{
    double x[3], y[3], z[3], d[3];
    sample_frame(ax[GN_AX_SAMPLE_THETA], ax[GN_AX_SAMPLE_PHI], x, y, z);
    /* The lamp is lab +x: its sample-frame components are the frame vectors' x parts. */
    i[0] = x[0], i[1] = y[0], i[2] = z[0];
    head_dir(ax[GN_AX_DET1], ax[GN_AX_DET2], d);
    o[0] = d[0] * x[0] + d[1] * x[1] + d[2] * x[2];
    o[1] = d[0] * y[0] + d[1] * y[1] + d[2] * y[2];
    o[2] = d[0] * z[0] + d[1] * z[1] + d[2] * z[2];
}

void gn_geom_to_sample(const double ax[GN_NAXES], gn_angles *out)
{
    double i[3], o[3];
    gn_geom_vectors(ax, i, o);
    angles_of(i[0], i[1], i[2], &out->theta_i, &out->phi_i);
    angles_of(o[0], o[1], o[2], &out->theta_o, &out->phi_o);
}

void gn_geom_frame_init(gn_geom_frame *f, double theta_i, double phi_i)
{
    f->theta_i = theta_i, f->phi_i = phi_i;
    sample_frame(theta_i, phi_i, f->x, f->y, f->z);
}

void gn_geom_frame_to_axes(const gn_geom_frame *f, double st, double ct, double sp, double cp,
                           double prev_det1, double ax[GN_NAXES], double d[3])
{
    ax[GN_AX_SAMPLE_THETA] = f->theta_i;
    ax[GN_AX_SAMPLE_PHI] = f->phi_i;
    double ox = st * cp, oy = st * sp, oz = ct;
    for (int k = 0; k < 3; k++)
        d[k] = ox * f->x[k] + oy * f->y[k] + oz * f->z[k];
    double horiz = hypot(d[0], d[1]);
    ax[GN_AX_DET2] = atan2(d[2], horiz) / DEG;
    /* Straight up or down the azimuth is free: keep the arm where it is. */
    if (horiz < 1e-12) {
        ax[GN_AX_DET1] = prev_det1;
    } else {
        /* det1 runs 0–360° with its wrap at the lamp, where the head cannot go anyway. */
        double az = atan2(d[1], d[0]) / DEG;
        ax[GN_AX_DET1] = az < 0 ? az + 360 : az;
    }
}

int gn_geom_to_axes(const gn_angles *a, double prev_det1, double ax[GN_NAXES])
{
    gn_geom_frame f;
    gn_geom_frame_init(&f, a->theta_i, a->phi_i);
    double d[3];
    gn_geom_frame_to_axes(&f, sin(a->theta_o * DEG), cos(a->theta_o * DEG), sin(a->phi_o * DEG),
                          cos(a->phi_o * DEG), prev_det1, ax, d);
    return 0;
}

double gn_geom_beam_angle(const double ax[GN_NAXES])
{
    double d[3];
    head_dir(ax[GN_AX_DET1], ax[GN_AX_DET2], d);
    double c = d[0]; /* lamp at +x */
    if (c > 1)
        c = 1;
    if (c < -1)
        c = -1;
    return acos(c) / DEG;
}
