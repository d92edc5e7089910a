/* sample.c — importance sampling of the basis model: a lobe is picked with probability
 * ∝ coefficient × cheap albedo estimate, the specular lobes draw visible normals
 * (gn_ggx_sample_vndf) and reflect or refract; gn_walter_pdf is the density of the whole
 * mixture, so sample weights f·|cos θo|/pdf are unbiased. Light from the back side is
 * handled in the mirrored frame, as in basis.c. */
#include "internal.h"

/* Lobe selection probabilities P[GN_LOBE_DIFFUSE_R..GN_LOBE_DIFFUSE_T] for |cos θi| = ci;
 * returns their unnormalised sum (0: nothing to sample). */
static double lobe_probs(const gn_walter *m, double ci, double P[4])
{
    const double *c = m->c;
    P[0] = fmax(c[GN_COL_KD], 0.0);
    P[1] = fmax(c[GN_COL_RA], 0.0) + fmax(c[GN_COL_RB], 0.0) * schlick_pow5(ci);
    P[2] = m->nl.tlobe == GN_TLOBE_NONE ? 0.0
                                        : fmax(c[GN_COL_T], 0.0) * fmax(schlick_1m(ci), 0.1);
    P[3] = fmax(c[GN_COL_KDT], 0.0);
    double s = P[0] + P[1] + P[2] + P[3];
    if (s > 0.0)
        for (int k = 0; k < 4; k++)
            P[k] /= s;
    return s;
}

/* Nonzero if m can be sampled at all. */
static int samplable(const gn_walter *m)
{
    return gn_walter_nl_check(&m->nl, NULL) == 0 && m->nl.tlobe != GN_TLOBE_CAL;
}

/* Cosine-weighted direction on the front hemisphere. */
static void cosine_dir(double u1, double u2, double o[3])
{
    double r = sqrt(u1), phi = 2.0 * M_PI * u2;
    v3_set(o, r * cos(phi), r * sin(phi), sqrt(fmax(0.0, 1.0 - u1)));
}

/* Density of the specular transmission lobe alone for i front, o back (per sr of o);
 * WALTER: i's medium has index ni, o's index no (one of them 1, as in gn_lobe_walter). */
static double pdf_t(const gn_walter_nl *nl, const double i[3], const double o[3], double ni,
                    double no)
{
    double a = nl->alpha_t;
    if (nl->tlobe == GN_TLOBE_THIN) {
        double h[3] = { i[0] + o[0], i[1] + o[1], i[2] - o[2] };
        if (v3_normalize(h) < 1e-300)
            return 0.0;
        return 0.25 * gn_ggx_vis(i, a, a) * gn_ggx_d(h, a, a);
    }
    double u[3];
    for (int k = 0; k < 3; k++)
        u[k] = ni == 1.0 ? fma(no, o[k], i[k]) : fma(ni, i[k], no * o[k]);
    double n2 = v3_dot(u, u);
    if (!(n2 > 1e-300))
        return 0.0;
    double s = (u[2] < 0.0 ? -1.0 : 1.0) / sqrt(n2);
    double h[3] = { s * u[0], s * u[1], s * u[2] };
    double ih = v3_dot(i, h), oh = v3_dot(o, h);
    if (!(ih > 0.0) || !(oh < 0.0))
        return 0.0;
    /* VNDF density of h × |dωh/dωo| = no²|o·h|/|ni i + no o|² (Walter 2007 eq. 17) */
    return gn_ggx_vis(i, a, a) * ih * gn_ggx_d(h, a, a) * (no * no * -oh / n2);
}

double gn_walter_pdf(const gn_walter *m, const double i[3], const double o[3])
{
    double P[4];
    if (!samplable(m) || !(i[2] * o[2] != 0.0) || !(lobe_probs(m, fabs(i[2]), P) > 0.0))
        return 0.0;
    int back = i[2] < 0.0;
    double fi[3], fo[3];
    if (back) {
        v3_mirror(fi, i);
        v3_mirror(fo, o);
    } else {
        v3_set(fi, i[0], i[1], i[2]);
        v3_set(fo, o[0], o[1], o[2]);
    }
    const gn_walter_nl *nl = &m->nl;
    if (fo[2] > 0.0) {
        double p = P[0] * fo[2] / M_PI;
        double h[3] = { fi[0] + fo[0], fi[1] + fo[1], fi[2] + fo[2] };
        if (P[1] > 0.0 && v3_normalize(h) >= 1e-300)
            p += P[1] * 0.25 * gn_ggx_vis(fi, nl->alpha_rx, nl->alpha_ry) *
                 gn_ggx_d(h, nl->alpha_rx, nl->alpha_ry);
        return p;
    }
    double p = P[3] * -fo[2] / M_PI;
    if (P[2] > 0.0)
        p += P[2] * (back ? pdf_t(nl, fi, fo, nl->eta, 1.0) : pdf_t(nl, fi, fo, 1.0, nl->eta));
    return p;
}

int gn_walter_sample(const gn_walter *m, const double i[3], const double u[3],
                     gn_bsdf_sample *s)
{
    double P[4];
    v3_set(s->o, 0.0, 0.0, 0.0);
    s->pdf = s->f = 0.0;
    s->lobe = GN_LOBE_NONE;
    if (!samplable(m) || !(lobe_probs(m, fabs(i[2]), P) > 0.0))
        return GN_EINVAL;
    if (!(i[2] != 0.0))
        return 0;
    int back = i[2] < 0.0;
    double fi[3], o[3], h[3];
    if (back)
        v3_mirror(fi, i);
    else
        v3_set(fi, i[0], i[1], i[2]);
    const gn_walter_nl *nl = &m->nl;
    gn_lobe lobe = GN_LOBE_NONE;
    for (int k = 0; k < 4; k++)
        if (P[k] > 0.0)
            lobe = (gn_lobe)k; /* the last one with P > 0 takes rounding leftovers */
    double acc = 0.0;
    for (int k = 0; k < 4; k++) {
        acc += P[k];
        if (u[0] < acc && P[k] > 0.0) {
            lobe = (gn_lobe)k;
            break;
        }
    }
    switch (lobe) {
    case GN_LOBE_DIFFUSE_R:
        cosine_dir(u[1], u[2], o);
        break;
    case GN_LOBE_SPECULAR_R:
        gn_ggx_sample_vndf(fi, nl->alpha_rx, nl->alpha_ry, u[1], u[2], h);
        reflect_dir(fi, h, o);
        if (!(o[2] > 0.0))
            return 0;
        break;
    case GN_LOBE_SPECULAR_T:
        gn_ggx_sample_vndf(fi, nl->alpha_t, nl->alpha_t, u[1], u[2], h);
        if (nl->tlobe == GN_TLOBE_THIN) {
            reflect_dir(fi, h, o);
            if (!(o[2] > 0.0))
                return 0;
            o[2] = -o[2];
        } else if (!refract_dir(fi, h, back ? 1.0 / nl->eta : nl->eta, o) || !(o[2] < 0.0)) {
            return 0;
        }
        break;
    default:
        cosine_dir(u[1], u[2], o);
        o[2] = -o[2];
        break;
    }
    if (back)
        o[2] = -o[2];
    s->pdf = gn_walter_pdf(m, i, o);
    if (!(s->pdf > 0.0))
        return 0; /* landed exactly in the plane */
    v3_set(s->o, o[0], o[1], o[2]);
    s->f = gn_walter_value(m, i, o);
    s->lobe = lobe;
    return 0;
}
