/* lobe_walter.c — Walter 2007 rough refraction in the physical form (the model of
 * notes/walter-fit.md §2): microfacet normal −(i + η o) oriented to +z, χ⁺ on both
 * directions, denominator |ni i + no o|² (≥ (no − ni)², computed with fma so that it
 * keeps full relative precision as η → 1), Schlick factor 1 − (1 − cos)^5 at the cosine on the
 * lower-index side, radiance convention (integrates over o to the transmitted fraction). */
#include "internal.h"

/* Contract: i unit with iz > 0 (light side, index ni), o unit with oz < 0 (index no),
 * ni, no > 0, ni ≠ no; one of them is 1 (the front medium), so that ni·i + no·o is one
 * exactly rounded fma per component (no rounded 1/η enters the narrow lobes).
 * Returns the column without coefficient, 0 outside χ⁺. */
double gn_lobe_walter(const double i[3], const double o[3], double alpha, double ni, double no)
{
    double u[3];
    for (int k = 0; k < 3; k++)
        u[k] = ni == 1.0 ? fma(no, o[k], i[k]) : fma(ni, i[k], no * o[k]);
    double n2 = v3_dot(u, u);
    if (!(n2 > 1e-300))
        return 0.0;
    double s = (u[2] < 0.0 ? -1.0 : 1.0) / sqrt(n2); /* h = ±u/|u| with hz ≥ 0 */
    double h[3] = { s * u[0], s * u[1], s * u[2] };
    double ih = v3_dot(i, h), oh = v3_dot(o, h);
    if (!(ih > 0.0) || !(oh < 0.0))
        return 0.0;
    double c = no > ni ? ih : -oh;
    if (c > 1.0)
        c = 1.0;
    return schlick_1m(c) * ih * (-oh) * (no * no / n2) * gn_ggx_d(h, alpha, alpha) *
           gn_ggx_vis(i, alpha, alpha) * gn_ggx_vis(o, alpha, alpha);
}
