/* lobe_cal.c — the transmission lobe of RADIANCE's src/cal/cal/WalterBSDF.cal, with the
 * file's conventions kept exactly and only the arithmetic in stable form:
 *   ĥ = −(σi i + σo o)/|…| ∝ −(i + η o), η = σo/σi tied to i's side, never flipped;
 *   no χ⁺; Schlick at the signed i·ĥ; the whole lobe clamped at 0 (noneg), which is
 *   1 − (1 − i·ĥ)^5 ≤ 0 ⇔ i·ĥ ≤ 0; |i·ĥ o·ĥ/(iz oz)|; G(iz)·G(oz) on macro cosines
 *   (G(x)/|x| is the V form); flux form η²/(i·ĥ + η o·ĥ)² = η²/|i + η o|².
 * The file's D(ĥz) and G(x) are even, so they equal gn_ggx_d and gn_ggx_vis·|x|. */
#include "internal.h"

/* Contract: i, o unit with iz·oz < 0 (either side), eta = sigma_o/sigma_i > 0. */
double gn_lobe_cal(const double i[3], const double o[3], double alpha, double eta)
{
    double u[3] = { fma(eta, o[0], i[0]), fma(eta, o[1], i[1]), fma(eta, o[2], i[2]) };
    double n2 = v3_dot(u, u);
    if (!(n2 > 1e-300))
        return 0.0; /* RADIANCE: division by zero */
    double s = -1.0 / sqrt(n2);
    double h[3] = { s * u[0], s * u[1], s * u[2] };
    double ih = v3_dot(i, h), oh = v3_dot(o, h);
    if (!(ih > 0.0))
        return 0.0; /* noneg(): 1 − Ft < 0 */
    if (ih > 1.0)
        ih = 1.0;
    return schlick_1m(ih) * fabs(ih * oh) * (eta * eta / n2) * gn_ggx_d(h, alpha, alpha) *
           gn_ggx_vis(i, alpha, alpha) * gn_ggx_vis(o, alpha, alpha);
}
