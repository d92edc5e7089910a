/* lobe_refl.c — the two lobes that are a GGX reflection: the reflection lobe itself
 * (columns RA and RB, isotropic or anisotropic) and the thin-sheet transmission lobe,
 * which is the reflection lobe of the outgoing direction mirrored through the surface
 * (glTF KHR_materials_transmission, h = normalize(i + (ox, oy, −oz))). Stable forms:
 * D in components, V = G1/|vz|, value = D·Vi·Vo/4 (no 1/(4 iz oz)). */
#include "internal.h"

/* Contract: i, o unit with iz > 0, oz > 0. χ⁺ holds automatically: h = (i+o)/|i+o|
 * has hz > 0 and i·h = o·h ≥ 0. */
void gn_lobe_refl(const double i[3], const double o[3], double ax, double ay,
                  double *a, double *b)
{
    double h[3] = { i[0] + o[0], i[1] + o[1], i[2] + o[2] };
    if (v3_normalize(h) < 1e-300) {
        *a = *b = 0.0;
        return;
    }
    /* 1 − i·h = |i − h|²/2 for unit i, h: no cancellation as i·h → 1 */
    double d[3] = { i[0] - h[0], i[1] - h[1], i[2] - h[2] };
    double t = 0.5 * v3_dot(d, d), t2 = t * t;
    double base = 0.25 * gn_ggx_d(h, ax, ay) * gn_ggx_vis(i, ax, ay) * gn_ggx_vis(o, ax, ay);
    *a = base;
    *b = base * (t < 1.0 ? t2 * t2 * t : 1.0);
}

/* Contract: i unit with iz > 0, o unit with oz < 0. */
double gn_lobe_thin(const double i[3], const double o[3], double alpha)
{
    double h[3] = { i[0] + o[0], i[1] + o[1], i[2] - o[2] };
    if (v3_normalize(h) < 1e-300)
        return 0.0;
    double c = v3_dot(i, h);
    c = c < 0.0 ? 0.0 : (c > 1.0 ? 1.0 : c);
    return 0.25 * schlick_1m(c) * gn_ggx_d(h, alpha, alpha) * gn_ggx_vis(i, alpha, alpha) *
           gn_ggx_vis(o, alpha, alpha);
}
