/* basis.c — the model as a linear basis: picks reflection or transmission from the
 * sides of i and o, maps light from the back into the front frame (see bsdf.h,
 * gn_tlobe), and fills the GN_WALTER_NCOL columns that the fit projects out. */
#include "internal.h"

static int finite_pos(double x)
{
    return isfinite(x) && x > 0.0;
}

/* Nonzero if nl satisfies the contract of gn_walter_nl_check (no message). */
static int nl_valid(const gn_walter_nl *nl)
{
    if (!nl || !finite_pos(nl->alpha_rx) || !finite_pos(nl->alpha_ry))
        return 0;
    switch (nl->tlobe) {
    case GN_TLOBE_NONE:
        return 1;
    case GN_TLOBE_THIN:
        return finite_pos(nl->alpha_t);
    case GN_TLOBE_WALTER:
    case GN_TLOBE_CAL:
        return finite_pos(nl->alpha_t) && finite_pos(nl->eta) && fabs(nl->eta - 1.0) >= 1e-7;
    }
    return 0;
}

int gn_walter_nl_check(const gn_walter_nl *nl, gn_err *err)
{
    if (!nl)
        return gn_err_set(err, GN_EINVAL, "bsdf: no nonlinear parameters");
    if (nl->tlobe < GN_TLOBE_NONE || nl->tlobe > GN_TLOBE_THIN)
        return gn_err_set(err, GN_EINVAL, "bsdf: tlobe %d unknown", (int)nl->tlobe);
    if (!finite_pos(nl->alpha_rx) || !finite_pos(nl->alpha_ry))
        return gn_err_set(err, GN_ERANGE, "bsdf: alpha_rx %g, alpha_ry %g: need finite > 0",
                          nl->alpha_rx, nl->alpha_ry);
    if (nl->tlobe != GN_TLOBE_NONE && !finite_pos(nl->alpha_t))
        return gn_err_set(err, GN_ERANGE, "bsdf: alpha_t %g: need finite > 0", nl->alpha_t);
    if ((nl->tlobe == GN_TLOBE_WALTER || nl->tlobe == GN_TLOBE_CAL) &&
        !(finite_pos(nl->eta) && fabs(nl->eta - 1.0) >= 1e-7))
        return gn_err_set(err, GN_ERANGE, "bsdf: eta %.17g: need finite > 0 and |eta-1| >= 1e-7",
                          nl->eta);
    return 0;
}

int gn_walter_basis(const gn_walter_nl *nl, const double i[3], const double o[3],
                    double col[GN_WALTER_NCOL])
{
    for (int k = 0; k < GN_WALTER_NCOL; k++)
        col[k] = 0.0;
    if (!nl_valid(nl))
        return GN_EINVAL;
    double side = i[2] * o[2];
    if (!(side != 0.0))
        return 0; /* in the surface plane (or NaN): 0 */
    int back = i[2] < 0.0;
    double fi[3], fo[3]; /* the pair in the frame where i is on the front */
    if (back) {
        v3_mirror(fi, i);
        v3_mirror(fo, o);
    } else {
        v3_set(fi, i[0], i[1], i[2]);
        v3_set(fo, o[0], o[1], o[2]);
    }
    if (side > 0.0) {
        col[GN_COL_KD] = 1.0 / M_PI;
        gn_lobe_refl(fi, fo, nl->alpha_rx, nl->alpha_ry, &col[GN_COL_RA], &col[GN_COL_RB]);
        return 0;
    }
    col[GN_COL_KDT] = 1.0 / M_PI;
    switch (nl->tlobe) {
    case GN_TLOBE_NONE:
        break;
    case GN_TLOBE_WALTER:
        col[GN_COL_T] = back ? gn_lobe_walter(fi, fo, nl->alpha_t, nl->eta, 1.0)
                             : gn_lobe_walter(fi, fo, nl->alpha_t, 1.0, nl->eta);
        break;
    case GN_TLOBE_THIN:
        col[GN_COL_T] = gn_lobe_thin(fi, fo, nl->alpha_t);
        break;
    case GN_TLOBE_CAL:
        col[GN_COL_T] = gn_lobe_cal(i, o, nl->alpha_t, nl->eta); /* literal: no flip */
        break;
    }
    return 0;
}

double gn_walter_dot(const double c[GN_WALTER_NCOL], const double col[GN_WALTER_NCOL])
{
    double s = 0.0;
    for (int k = 0; k < GN_WALTER_NCOL; k++)
        s += c[k] * col[k];
    return s;
}
