/* export_mitsuba.c — Mitsuba 3 export: blendbsdf(0.5) of twosided(blendbsdf(0.5) of diffuse
 * and a GGX roughconductor with material "none" (F = 1; the fitted scale in
 * specular_reflectance)) and a GGX roughdielectric carrying only transmission (exact
 * Fresnel, radiance-mode 1/η², specular_transmittance = the fitted kst). The blend weights
 * are folded into the reflectances. gn_export_mitsuba_eval re-evaluates the XML with
 * Mitsuba's formulas — its eval() returns f·|cos θ| of the light direction, divided back
 * here — with wi = the viewer (our o) and wo = the light (our i). Components not wanted
 * are left out: reflection only has no dielectric (and no outer blend), transmission only
 * no twosided reflection element; front-only reflection is the one-sided element. */
#include "internal.h"

#include <stdio.h>

/* The values written into the XML and its structure: refl the reflection sides written
 * (GN_X_RF: the front only — Mitsuba's surface BSDFs are black from the back; GN_X_RB:
 * twosided with a black front; both: twosided), trans the roughdielectric (both
 * transmission directions: one plugin), outer the 0.5 blend of the two when both are
 * there. The blend weights are folded into the reflectances. */
typedef struct mts {
    double rd, sr, st, ar, at, eta;
    unsigned refl;
    int trans, outer;
} mts;

static void mts_of(const gn_fit_result *r, unsigned parts, mts *x)
{
    const gn_walter *m = &r->model;
    double a = m->c[GN_COL_RA], b = m->c[GN_COL_RB];
    double c45 = sqrt(0.5), t45 = 1 - c45;
    x->refl = parts & GN_X_R;
    x->trans = (parts & GN_X_T) && m->nl.tlobe != GN_TLOBE_THIN && m->c[GN_COL_T] > 0;
    x->outer = x->refl && x->trans;
    double w = x->outer ? 2.0 : 1.0;
    x->rd = 2.0 * w * m->c[GN_COL_KD];
    x->sr = 2.0 * w * (a + b * t45 * t45 * t45 * t45 * t45); /* Schlick at θd = 45° */
    x->ar = m->nl.alpha_rx;
    x->at = m->nl.alpha_t;
    x->eta = m->nl.eta;
    double f0 = (x->eta - 1) / (x->eta + 1);
    x->st = x->trans ? w * m->c[GN_COL_T] / (1 - f0 * f0) : 0.0;
}

/* The reflection element (diffuse + GGX conductor, blended 0.5), indented by ind, with
 * the id attribute when id is not NULL. */
static void refl_element(FILE *f, const mts *x, int ind, const char *id)
{
    fprintf(f, "%*s<bsdf type=\"blendbsdf\"", ind, "");
    if (id)
        fprintf(f, " id=\"%s\"", id);
    fprintf(f, ">\n"
               "%*s  <float name=\"weight\" value=\"0.5\"/>\n"
               "%*s  <bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"%.9g\"/></bsdf>\n"
               "%*s  <bsdf type=\"roughconductor\">\n"
               "%*s    <string name=\"distribution\" value=\"ggx\"/>\n"
               "%*s    <float name=\"alpha\" value=\"%.9g\"/>\n"
               "%*s    <string name=\"material\" value=\"none\"/>\n"
               "%*s    <rgb name=\"specular_reflectance\" value=\"%.9g\"/>\n"
               "%*s  </bsdf>\n%*s</bsdf>\n",
            ind, "", ind, "", x->rd, ind, "", ind, "", ind, "", x->ar, ind, "", ind, "",
            x->sr, ind, "", ind, "");
}

int gn_export_mitsuba(const gn_fit_result *r, const char *dir, const char *base, unsigned parts,
                      gn_export_files *files, gn_text *nt, gn_err *e)
{
    mts x;
    mts_of(r, parts, &x);
    if (!x.refl && !x.trans)
        return gn_err_set(e, GN_EINVAL,
                          "export mitsuba: the export wants transmission only and the fit's "
                          "transmission (%s) has no Mitsuba 3 plugin: nothing to write",
                          r->model.c[GN_COL_T] > 0 ? "thin-sheet lobe" : "none fitted");
    char path[4096];
    int rc = gn_export_name(dir, base, ".mitsuba.xml", path, sizeof path, files, e);
    if (rc)
        return rc;
    FILE *f = fopen(path, "w");
    if (!f)
        return gn_err_set(e, GN_EIO, "%s: cannot create", path);
    fprintf(f, "<!-- %s.mitsuba.xml: Mitsuba 3 BSDF from gonio fit walter (variant %s). Blend weights\n"
               "     0.5 are folded into the reflectances; see the list of what is not\n"
               "     representable in the comment at the end. -->\n",
            base, gn_fit_variant_name(r->variant));
    int ind = 0;
    if (x.outer) {
        fprintf(f, "<bsdf type=\"blendbsdf\" id=\"%s\">\n  <float name=\"weight\" value=\"0.5\"/>\n",
                base);
        ind = 2;
    }
    if (x.refl == GN_X_RF) {
        refl_element(f, &x, ind, x.outer ? NULL : base);
    } else if (x.refl) {
        if (x.outer)
            fprintf(f, "%*s<bsdf type=\"twosided\">\n", ind, "");
        else
            fprintf(f, "<bsdf type=\"twosided\" id=\"%s\">\n", base);
        if (x.refl == GN_X_RB)
            fprintf(f, "%*s  <bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0\"/></bsdf>\n",
                    ind, "");
        refl_element(f, &x, ind + 2, NULL);
        fprintf(f, "%*s</bsdf>\n", ind, "");
    }
    if (x.trans)
        fprintf(f, "%*s<bsdf type=\"roughdielectric\"%s%s%s>\n"
                   "%*s  <string name=\"distribution\" value=\"ggx\"/>\n"
                   "%*s  <float name=\"alpha\" value=\"%.9g\"/>\n"
                   "%*s  <float name=\"int_ior\" value=\"%.9g\"/>\n"
                   "%*s  <float name=\"ext_ior\" value=\"1\"/>\n"
                   "%*s  <rgb name=\"specular_reflectance\" value=\"0\"/>\n"
                   "%*s  <rgb name=\"specular_transmittance\" value=\"%.9g\"/>\n%*s</bsdf>\n",
                ind, "", x.outer ? "" : " id=\"", x.outer ? "" : base, x.outer ? "" : "\"", ind,
                "", ind, "", x.at, ind, "", x.eta, ind, "", ind, "", ind, "", x.st, ind, "");
    if (x.outer)
        fputs("</bsdf>\n", f);
    if (x.refl)
        gn_text_add(nt, "- Schlick growth of the reflection lobe (free f0r): F = 1 x "
                    "specular_reflectance (Schlick at 45 deg folded in)\n");
    if (x.refl == GN_X_RB)
        gn_text_add(nt, "- back-side reflection only: twosided with a black diffuse front\n");
    if (x.trans)
        gn_text_add(nt, "- transmission Fresnel: exact for eta %.6g instead of Schlick with kst*(1-f0t)\n",
                    x.eta);
    if (x.trans && (parts & GN_X_T) != GN_X_T)
        gn_text_add(nt, "- roughdielectric transmits both ways: %s comes with %s\n",
                    parts & GN_X_TF ? "t_front" : "t_back", parts & GN_X_TF ? "t_back" : "t_front");
    if (!(parts & GN_X_T))
        gn_text_add(nt, "- transmission: not wanted, omitted\n");
    if (!(parts & GN_X_R))
        gn_text_add(nt, "- reflection: not wanted, omitted\n");
    if ((parts & GN_X_T) && r->model.nl.tlobe == GN_TLOBE_THIN && r->model.c[GN_COL_T] > 0)
        gn_text_add(nt, "- thin-sheet transmission lobe: no Mitsuba 3 plugin, dropped\n");
    if ((parts & GN_X_T) && r->model.nl.tlobe == GN_TLOBE_CAL)
        gn_text_add(nt, "- WalterBSDF.cal back-facing microfacets: Mitsuba applies chi+\n");
    if ((parts & GN_X_T) && r->model.c[GN_COL_KDT] > 0)
        gn_text_add(nt, "- diffuse transmission kdt = %.6g: no stock Mitsuba 3 plugin, dropped\n",
                    r->model.c[GN_COL_KDT]);
    if (x.rd > 1 || x.sr > 1 || x.st > 1)
        gn_text_add(nt, "- scaled reflectances exceed 1 (blend weights folded in); keep them\n");
    if ((x.refl && x.ar < 1e-4) || (x.trans && x.at < 1e-4))
        gn_text_add(nt, "- alpha below 1e-4: Mitsuba clamps it\n");
    fprintf(f, "<!-- not representable:\n%s-->\n", nt->s ? nt->s : "");
    if (fclose(f) != 0)
        return gn_err_set(e, GN_EIO, "%s: write failed", path);
    return 0;
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Mitsuba's smith_g1 with its side test. */
static double g1m(const double v[3], const double m[3], double a)
{
    if (!(dot3(v, m) * v[2] > 0))
        return 0.0;
    return gn_x_g1(v, a);
}

double gn_export_mitsuba_eval(const gn_fit_result *r, unsigned parts, const double i[3],
                              const double o[3])
{
    mts x;
    mts_of(r, parts, &x);
    const double *wi = o, *wo = i; /* Mitsuba: wi towards the viewer, wo towards the light */
    double ci = wi[2], co = wo[2];
    if (ci == 0 || co == 0)
        return 0.0;
    double val = 0.0; /* eval(): f·|cos θ_wo| */
    double ow = x.outer ? 0.5 : 1.0;
    if (ci * co > 0) {
        /* twosided: both flipped to the front when wi is behind; one-sided (front only):
         * black from the back; back only: the black diffuse in front */
        if ((x.refl & (ci > 0 ? GN_X_RF : GN_X_RB)) == 0)
            return 0.0;
        double a[3] = {wi[0], wi[1], fabs(ci)}, b[3] = {wo[0], wo[1], fabs(co)};
        double d = x.rd / M_PI * b[2];
        double m[3] = {a[0] + b[0], a[1] + b[1], a[2] + b[2]}, n = sqrt(dot3(m, m));
        for (int k = 0; k < 3; k++)
            m[k] /= n;
        double cond = x.sr * gn_x_ggx_d(m, x.ar) * g1m(a, m, x.ar) * g1m(b, m, x.ar) / (4 * a[2]);
        val = ow * (0.5 * d + 0.5 * cond);
    } else if (x.trans) {
        double eta = ci > 0 ? x.eta : 1.0 / x.eta;
        double m[3] = {wi[0] + eta * wo[0], wi[1] + eta * wo[1], wi[2] + eta * wo[2]};
        double n = sqrt(dot3(m, m));
        if (!(n > 0))
            return 0.0;
        double sg = m[2] < 0 ? -1.0 : 1.0;
        for (int k = 0; k < 3; k++)
            m[k] *= sg / n;
        double dwi = dot3(wi, m), dwo = dot3(wo, m);
        if (!(dwi * ci > 0 && dwo * co > 0))
            return 0.0;
        double F = gn_x_fresnel(dwi, x.eta);
        double G = g1m(wi, m, x.at) * g1m(wo, m, x.at);
        double scale = 1.0 / (eta * eta); /* radiance mode */
        double v = fabs(scale * (1 - F) * gn_x_ggx_d(m, x.at) * G * eta * eta * dwi * dwo /
                        (ci * (dwi + eta * dwo) * (dwi + eta * dwo)));
        val = ow * x.st * v;
    }
    return val / fabs(co);
}
