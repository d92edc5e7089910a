/* ggx.c — GGX (Trowbridge–Reitz) primitives in the numerically stable forms of
 * notes/walter-fit.md §3: the anisotropic NDF in components, the Smith visibility
 * G1/|vz| that stays finite at grazing, and visible-normal sampling with its density.
 * Every lobe in bsdf/ is built from these. */
#include "internal.h"

double gn_ggx_d(const double h[3], double ax, double ay)
{
    double x = h[0] / ax, y = h[1] / ay;
    double s = x * x + y * y + h[2] * h[2];
    return 1.0 / (M_PI * ax * ay * s * s);
}

double gn_ggx_vis(const double v[3], double ax, double ay)
{
    double x = ax * v[0], y = ay * v[1], z = fabs(v[2]);
    return 2.0 / (z + sqrt(z * z + x * x + y * y));
}

double gn_ggx_g1(const double v[3], double ax, double ay)
{
    return fabs(v[2]) * gn_ggx_vis(v, ax, ay);
}

void gn_ggx_sample_vndf(const double v[3], double ax, double ay, double u1, double u2,
                        double h[3])
{
    double vs[3], c[3];
    vndf_stretch(v, ax, ay, vs);
    double phi = 2.0 * M_PI * u1;
    double z = (1.0 - u2) * (1.0 + vs[2]) - vs[2];
    double s2 = 1.0 - z * z;
    double s = s2 > 0.0 ? sqrt(s2) : 0.0;
    v3_set(c, s * cos(phi), s * sin(phi), z);
    vndf_from_cap(vs, c, ax, ay, h);
}

double gn_ggx_pdf_vndf(const double v[3], const double h[3], double ax, double ay)
{
    double vh = v3_dot(v, h);
    if (!(vh > 0.0) || !(v[2] > 0.0))
        return 0.0;
    return gn_ggx_vis(v, ax, ay) * vh * gn_ggx_d(h, ax, ay);
}
