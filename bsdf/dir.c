/* dir.c — direction ↔ angle conventions: pab-opto degrees (DESIGN.md §3), the RADIANCE
 * XML frame (φ_radiance = φ + 90° − upphi) and the front/back naming of the four BSDF
 * components in RADIANCE and in the LBNL XML. */
#include "internal.h"

/* sin and cos of x degrees, exact at multiples of 90° (reduce to [−45°, 45°] first). */
static void sincosd(double x, double *s, double *c)
{
    double r = fmod(x, 360.0); /* exact */
    double q = nearbyint(r / 90.0);
    r -= 90.0 * q; /* exact: |r| ≤ 45 */
    double rs = sin(r * (M_PI / 180.0)), rc = cos(r * (M_PI / 180.0));
    int n = ((int)q % 4 + 4) % 4;
    switch (n) {
    case 0: *s = rs; *c = rc; break;
    case 1: *s = rc; *c = -rs; break;
    case 2: *s = -rs; *c = -rc; break;
    default: *s = -rc; *c = rs; break;
    }
    *s += 0.0; /* −0 → +0: θ = 90° lies in the plane, not "behind" it */
    *c += 0.0;
}

/* x wrapped into [0, 360). */
static double wrap360(double x)
{
    double r = fmod(x, 360.0);
    if (r < 0.0)
        r += 360.0;
    if (r >= 360.0)
        r = 0.0;
    return r;
}

void gn_dir_from_pab(double theta_deg, double phi_deg, double v[3])
{
    double st, ct, sp, cp;
    sincosd(theta_deg, &st, &ct);
    sincosd(phi_deg, &sp, &cp);
    v3_set(v, st * cp, st * sp, ct);
}

void gn_dir_to_pab(const double v[3], double *theta_deg, double *phi_deg)
{
    double rho = hypot(v[0], v[1]);
    *theta_deg = atan2(rho, v[2]) * (180.0 / M_PI);
    *phi_deg = rho > 0.0 ? wrap360(atan2(v[1], v[0]) * (180.0 / M_PI)) : 0.0;
}

double gn_phi_pab_to_radiance(double phi_deg, double upphi_deg)
{
    return wrap360(phi_deg + 90.0 - upphi_deg);
}

double gn_phi_radiance_to_pab(double phi_radiance_deg, double upphi_deg)
{
    return wrap360(phi_radiance_deg - 90.0 + upphi_deg);
}

/* out = Rz(a)·v (out may alias v). */
static void rotate_z(const double v[3], double a_deg, double out[3])
{
    double s, c;
    sincosd(a_deg, &s, &c);
    double x = c * v[0] - s * v[1], y = s * v[0] + c * v[1];
    v3_set(out, x, y, v[2]);
}

void gn_dir_pab_to_radiance(const double v[3], double upphi_deg, double out[3])
{
    rotate_z(v, 90.0 - upphi_deg, out);
}

void gn_dir_radiance_to_pab(const double v[3], double upphi_deg, double out[3])
{
    rotate_z(v, upphi_deg - 90.0, out);
}

gn_part gn_part_of(const double i[3], const double o[3])
{
    int in_front = i[2] > 0.0, out_front = o[2] > 0.0;
    if (in_front && out_front)
        return GN_PART_RF;
    if (!in_front && !out_front)
        return GN_PART_RB;
    return in_front ? GN_PART_TF : GN_PART_TB;
}

const char *gn_part_name(gn_part p)
{
    static const char *const n[] = { "rf", "rb", "tf", "tb" };
    return (p >= GN_PART_RF && p <= GN_PART_TB) ? n[p] : "?";
}

const char *gn_part_xml_name(gn_part p)
{
    static const char *const n[] = { "Reflection Back", "Reflection Front", "Transmission Back",
                                     "Transmission Front" };
    return (p >= GN_PART_RF && p <= GN_PART_TB) ? n[p] : "?";
}
