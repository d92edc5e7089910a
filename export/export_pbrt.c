/* export_pbrt.c — pbrt-v4 export: a "mix" of a rough "dielectric" (GGX with
 * "bool remaproughness" false, so roughness = α; exact Fresnel, height-correlated Smith G,
 * radiance 1/η² scaling; one roughness for both lobes) and "diffusetransmission" carrying
 * the Lambert parts exactly (mix amount = (kd + kdt)/(kd + kdt + ksr·f0r + kst·(1−f0t))). gn_export_pbrt_eval re-evaluates it with
 * pbrt's DielectricBxDF formulas (wo towards the viewer = our o, wi towards the light =
 * our i), including pbrt's α < 1e-3 → specular rule (no glossy value then).
 * Components not wanted: reflection only is a mix of a rough "conductor" ("rgb
 * reflectance" r, so pbrt's eta = 1, k = 2√r/√(1−r); exact conductor Fresnel) and
 * "diffuse", both at r = kd + cra, mix amount kd/(kd + cra) — no transmitting material;
 * transmission only keeps the dielectric (pbrt-v4 has no interface that refracts without
 * its Fresnel reflection: noted) with the diffusetransmission's reflectance 0 (its default
 * is 0.25). pbrt's BxDFs reflect on both sides alike: one reflection side is noted. */
#include "internal.h"

#include <complex.h>
#include <stdio.h>
#include <string.h>

typedef struct pb {
    double alpha, eta, amount, R, T;
    int conductor; /* reflection only: conductor + diffuse */
    double refl;   /* the conductor's and the diffuse's reflectance */
} pb;

static void pb_of(const gn_fit_result *r, unsigned parts, pb *x)
{
    const gn_walter *m = &r->model;
    memset(x, 0, sizeof *x);
    if (!(parts & GN_X_T)) {
        x->conductor = 1;
        x->alpha = m->nl.alpha_rx;
        double kd = m->c[GN_COL_KD], a = m->c[GN_COL_RA];
        x->refl = fmin(1.0, kd + a);
        x->amount = kd + a > 0 ? kd / (kd + a) : 0.0;
        x->R = x->refl;
        return;
    }
    int trans = m->c[GN_COL_T] > 0 && r->active[GN_FP_ALPHA_T];
    x->alpha = trans ? m->nl.alpha_t : m->nl.alpha_rx;
    if (m->nl.tlobe == GN_TLOBE_THIN || !trans) {
        double f0 = fmin(fmax(r->params.f0r, 1e-6), 0.9);
        x->eta = (1 + sqrt(f0)) / (1 - sqrt(f0));
    } else {
        x->eta = m->nl.eta;
    }
    /* diffuse weight against the specular energy at normal incidence (a + t): the Lambert
     * parts come out exact, the dielectric (unit energy) gets the rest */
    double kd = parts & GN_X_R ? m->c[GN_COL_KD] : 0, kdt = m->c[GN_COL_KDT];
    double es = (parts & GN_X_R ? m->c[GN_COL_RA] : 0) + m->c[GN_COL_T];
    x->amount = kd + kdt > 0 ? (kd + kdt) / (kd + kdt + es) : 0.0;
    x->R = x->amount > 0 ? fmin(1.0, kd / x->amount) : 0;
    x->T = x->amount > 0 ? fmin(1.0, kdt / x->amount) : 0;
}

static int kd_clamped(const gn_fit_result *r)
{
    return r->model.c[GN_COL_KD] + r->model.c[GN_COL_RA] > 1;
}

/* The conductor + diffuse material of a reflection-only export. */
static void write_conductor(FILE *f, const char *base, const pb *x)
{
    fprintf(f, "MakeNamedMaterial \"%s_spec\" \"string type\" \"conductor\"\n"
               "    \"rgb reflectance\" [%.9g %.9g %.9g] \"float roughness\" %.9g "
               "\"bool remaproughness\" false\n"
               "MakeNamedMaterial \"%s_diff\" \"string type\" \"diffuse\"\n"
               "    \"rgb reflectance\" [%.9g %.9g %.9g]\n"
               "MakeNamedMaterial \"%s\" \"string type\" \"mix\"\n"
               "    \"string materials\" [\"%s_spec\" \"%s_diff\"] \"float amount\" %.9g\n",
            base, x->refl, x->refl, x->refl, x->alpha, base, x->R, x->R, x->R, base, base, base,
            x->amount);
}

int gn_export_pbrt(const gn_fit_result *r, const char *dir, const char *base, unsigned parts,
                   gn_export_files *files, gn_text *nt, gn_err *e)
{
    pb x;
    pb_of(r, parts, &x);
    const gn_walter *m = &r->model;
    if (x.conductor) {
        gn_text_add(nt, "- transmission: not wanted, omitted (conductor + diffuse, no "
                    "transmitting material)\n");
        gn_text_add(nt, "- Schlick growth with the free f0r: pbrt's conductor Fresnel for eta 1, "
                    "k from reflectance %.6g\n", x.refl);
        gn_text_add(nt, "- Smith G: pbrt uses the height-correlated form, the fit the separable one\n");
        if ((parts & GN_X_R) != GN_X_R)
            gn_text_add(nt, "- %s only: pbrt's conductor and diffuse reflect on both sides alike\n",
                        parts & GN_X_RF ? "r_front" : "r_back");
        if (kd_clamped(r))
            gn_text_add(nt, "- kd + ksr f0r > 1: reflectance clamped to 1\n");
    } else {
        if (m->nl.tlobe != GN_TLOBE_THIN && r->active[GN_FP_ALPHA_T] &&
            fabs(m->nl.alpha_rx - m->nl.alpha_t) > 1e-6 * m->nl.alpha_t)
            gn_text_add(nt, "- one roughness for both lobes: alpha_r %.6g replaced by alpha_t "
                        "%.6g\n", m->nl.alpha_rx, m->nl.alpha_t);
        gn_text_add(nt, "- ksr, kst scales and the free Schlick f0r: pbrt's dielectric has exact "
                    "Fresnel for eta %.6g and unit energy, weighted by 1 - amount = %.6g\n",
                    x.eta, 1 - x.amount);
        gn_text_add(nt, "- Smith G: pbrt uses the height-correlated form, the fit the separable "
                    "one\n");
        if (m->nl.tlobe == GN_TLOBE_THIN)
            gn_text_add(nt, "- thin-sheet lobe: replaced by refraction through eta %.6g (from "
                        "f0r)\n", x.eta);
    }
    if (x.alpha < 1e-3)
        gn_text_add(nt, "- alpha %.3g < 1e-3: pbrt-v4 renders the lobe as perfectly specular\n",
                    x.alpha);
    if (!x.conductor && !(parts & GN_X_R))
        gn_text_add(nt, "- reflection: not wanted; diffuse reflectance 0, but pbrt-v4's dielectric "
                    "keeps its Fresnel reflection (no refracting interface without it)\n");
    if (!x.conductor && (parts & GN_X_T) != GN_X_T)
        gn_text_add(nt, "- the dielectric transmits both ways: %s comes with %s\n",
                    parts & GN_X_TF ? "t_front" : "t_back", parts & GN_X_TF ? "t_back" : "t_front");
    char path[4096];
    int rc = gn_export_name(dir, base, ".pbrt", path, sizeof path, files, e);
    if (rc)
        return rc;
    FILE *f = fopen(path, "w");
    if (!f)
        return gn_err_set(e, GN_EIO, "%s: cannot create", path);
    fprintf(f, "# %s.pbrt: pbrt-v4 material from gonio fit walter (variant %s)\n", base,
            gn_fit_variant_name(r->variant));
    fprintf(f, "# not representable:\n");
    for (const char *p = nt->s; p && *p;) {
        const char *q = strchr(p, '\n');
        int len = q ? (int)(q - p) : (int)strlen(p);
        fprintf(f, "#   %.*s\n", len, p);
        p = q ? q + 1 : p + len;
    }
    if (x.conductor)
        write_conductor(f, base, &x);
    else
        fprintf(f, "MakeNamedMaterial \"%s_spec\" \"string type\" \"dielectric\"\n"
               "    \"float eta\" %.9g \"float roughness\" %.9g \"bool remaproughness\" false\n"
               "MakeNamedMaterial \"%s_diff\" \"string type\" \"diffusetransmission\"\n"
               "    \"rgb reflectance\" [%.9g %.9g %.9g] \"rgb transmittance\" [%.9g %.9g %.9g]\n"
               "MakeNamedMaterial \"%s\" \"string type\" \"mix\"\n"
               "    \"string materials\" [\"%s_spec\" \"%s_diff\"] \"float amount\" %.9g\n",
            base, x.eta, x.alpha, base, x.R, x.R, x.R, x.T, x.T, x.T, base, base, base, x.amount);
    if (fclose(f) != 0)
        return gn_err_set(e, GN_EIO, "%s: write failed", path);
    return 0;
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* pbrt-v4's FrComplex for the relative index 1 + ik at cos θ (|cos|). */
static double fr_complex(double c, double k)
{
    c = fmin(fabs(c), 1.0);
    double complex eta = 1.0 + k * I;
    double complex s2t = (1.0 - c * c) / (eta * eta);
    double complex ct = csqrt(1.0 - s2t);
    double complex rpa = (eta * c - ct) / (eta * c + ct), rpe = (c - eta * ct) / (c + eta * ct);
    double a = cabs(rpa), b = cabs(rpe);
    return 0.5 * (a * a + b * b);
}

/* The reflection-only material: (1 − amount)·rough conductor + amount·diffuse. */
static double conductor_eval(const pb *x, const double *wi, const double *wo)
{
    if (!(wi[2] * wo[2] > 0))
        return 0.0;
    double spec = 0.0;
    if (x->alpha >= 1e-3) {
        double wm[3] = {wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]};
        double n = sqrt(wm[0] * wm[0] + wm[1] * wm[1] + wm[2] * wm[2]);
        if (n > 0) {
            double s = wm[2] < 0 ? -1.0 / n : 1.0 / n;
            for (int k = 0; k < 3; k++)
                wm[k] *= s;
            double r = fmin(x->refl, 0.9999);
            double k = 2 * sqrt(r) / sqrt(1 - r);
            double F = fr_complex(wo[0] * wm[0] + wo[1] * wm[1] + wo[2] * wm[2], k);
            double G = 1.0 / (1.0 + gn_x_lambda(wo, x->alpha) + gn_x_lambda(wi, x->alpha));
            spec = gn_x_ggx_d(wm, x->alpha) * F * G / fabs(4 * wi[2] * wo[2]);
        }
    }
    return (1 - x->amount) * spec + x->amount * x->R / M_PI;
}

double gn_export_pbrt_eval(const gn_fit_result *r, unsigned parts, const double i[3],
                           const double o[3])
{
    pb x;
    pb_of(r, parts, &x);
    if (x.conductor)
        return conductor_eval(&x, i, o);
    const double *wo = o, *wi = i; /* pbrt: wo towards the viewer, wi towards the light */
    double co = wo[2], ci = wi[2];
    if (co == 0 || ci == 0)
        return 0.0;
    int reflect = co * ci > 0;
    double diff = (reflect ? x.R : x.T) / M_PI;
    double spec = 0.0;
    if (x.alpha >= 1e-3) {
        double etap = reflect ? 1.0 : (co > 0 ? x.eta : 1.0 / x.eta);
        double wm[3] = {wi[0] * etap + wo[0], wi[1] * etap + wo[1], wi[2] * etap + wo[2]};
        double n = sqrt(dot3(wm, wm));
        if (n > 0) {
            double s = wm[2] < 0 ? -1.0 / n : 1.0 / n;
            for (int k = 0; k < 3; k++)
                wm[k] *= s;
            if (dot3(wm, wi) * ci >= 0 && dot3(wm, wo) * co >= 0) {
                double F = gn_x_fresnel(dot3(wo, wm), x.eta);
                double D = gn_x_ggx_d(wm, x.alpha);
                double G = 1.0 / (1.0 + gn_x_lambda(wo, x.alpha) + gn_x_lambda(wi, x.alpha));
                if (reflect) {
                    spec = D * G * F / fabs(4 * ci * co);
                } else {
                    double dd = dot3(wi, wm) + dot3(wo, wm) / etap;
                    double denom = dd * dd * ci * co;
                    spec = D * (1 - F) * G * fabs(dot3(wi, wm) * dot3(wo, wm) / denom);
                    spec /= etap * etap; /* radiance mode */
                }
            }
        }
    }
    return (1 - x.amount) * spec + x.amount * diff;
}
