/* export_gltf.c — glTF 2.0 material export (KHR_materials_transmission, _ior, _specular,
 * _volume with thickness 0 = thin-walled, _diffuse_transmission): the spec's BSDF is
 * fresnel_mix(ior, base = mix(diffuse, specular_btdf, transmission), layer = specular_brdf,
 * weight = specularFactor), one GGX roughness (α = roughness²) for both lobes, and a
 * thin-walled transmission lobe mirrored through the surface — the fit's thin variant.
 * Mapping: specularFactor = ksr and ior from f0r reproduce the reflection lobe exactly;
 * transmission and the diffuse parts match at normal incidence. gn_export_gltf_eval
 * re-evaluates the written material with the spec's formulas (V = viewer = our o). */
#include "internal.h"

#include <stdio.h>
#include <string.h>

typedef struct gl {
    double alpha, ior, f0, spec, trans, base, dtrans;
} gl;

static void gl_of(const gn_fit_result *r, gl *x)
{
    const gn_walter *m = &r->model;
    double a = m->c[GN_COL_RA], b = m->c[GN_COL_RB], t = m->c[GN_COL_T];
    double kd = m->c[GN_COL_KD], kdt = m->c[GN_COL_KDT];
    x->alpha = r->active[GN_FP_ALPHA_T] && t > 0 ? m->nl.alpha_t : m->nl.alpha_rx;
    x->spec = fmin(1.0, a + b);
    x->f0 = a + b > 0 ? fmin(fmax(a / (a + b), 1e-6), 0.9) : 0.04;
    double s = sqrt(x->f0);
    x->ior = (1 + s) / (1 - s);
    double keep = 1 - x->spec * x->f0; /* (1 − s·F) at normal incidence */
    x->trans = fmin(0.999, t / keep);
    double diffuse = (kd + kdt) / (keep * (1 - x->trans));
    x->base = fmin(1.0, diffuse);
    x->dtrans = kd + kdt > 0 ? kdt / (kd + kdt) : 0;
}

int gn_export_gltf(const gn_fit_result *r, const char *dir, const char *base, gn_text *nt,
                   gn_err *e)
{
    gl x;
    gl_of(r, &x);
    const gn_walter *m = &r->model;
    if (m->nl.tlobe != GN_TLOBE_THIN && m->c[GN_COL_T] > 0)
        gn_text_add(nt, "- refraction through eta %.6g: glTF's thin-walled lobe goes straight "
                    "through (no offset); fit --variant thin for a lossless export\n",
                    m->nl.eta);
    if (r->active[GN_FP_ALPHA_T] && fabs(m->nl.alpha_rx - m->nl.alpha_t) > 1e-6 * m->nl.alpha_t)
        gn_text_add(nt, "- one roughness for both lobes: alpha_r %.6g replaced by %.6g\n",
                    m->nl.alpha_rx, x.alpha);
    gn_text_add(nt, "- transmission and diffuse carry the spec's (1 - specular F) factor: exact at "
                "normal incidence only\n");
    if (m->c[GN_COL_RA] + m->c[GN_COL_RB] > 1)
        gn_text_add(nt, "- ksr > 1: specularFactor clamped to 1\n");
    if (x.base >= 1.0)
        gn_text_add(nt, "- diffuse parts too large for baseColor <= 1: clamped\n");
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.gltf.json", dir, base);
    FILE *f = fopen(path, "w");
    if (!f)
        return gn_err_set(e, GN_EIO, "%s: cannot create", path);
    fprintf(f,
            "{\n \"materials\": [{\n  \"name\": \"%s\",\n  \"doubleSided\": true,\n"
            "  \"pbrMetallicRoughness\": {\"baseColorFactor\": [%.9g, %.9g, %.9g, 1], "
            "\"metallicFactor\": 0, \"roughnessFactor\": %.9g},\n"
            "  \"extensions\": {\n"
            "   \"KHR_materials_transmission\": {\"transmissionFactor\": %.9g},\n"
            "   \"KHR_materials_ior\": {\"ior\": %.9g},\n"
            "   \"KHR_materials_specular\": {\"specularFactor\": %.9g},\n"
            "   \"KHR_materials_volume\": {\"thicknessFactor\": 0},\n"
            "   \"KHR_materials_diffuse_transmission\": {\"diffuseTransmissionFactor\": %.9g}\n"
            "  },\n  \"extras\": {\"generator\": \"gonio fit walter (variant %s)\", "
            "\"not_representable\": [",
            base, x.base, x.base, x.base, sqrt(x.alpha), x.trans, x.ior, x.spec, x.dtrans,
            gn_fit_variant_name(r->variant));
    int first = 1;
    for (const char *p = nt->s; p && *p;) {
        const char *q = strchr(p, '\n');
        int len = q ? (int)(q - p) : (int)strlen(p);
        if (len > 2)
            fprintf(f, "%s\"%.*s\"", first ? "" : ", ", len - 2, p + 2);
        first = 0;
        p = q ? q + 1 : p + len;
    }
    fprintf(f, "]}\n }],\n \"extensionsUsed\": [\"KHR_materials_transmission\", "
               "\"KHR_materials_ior\", \"KHR_materials_specular\", \"KHR_materials_volume\", "
               "\"KHR_materials_diffuse_transmission\"]\n}\n");
    if (fclose(f) != 0)
        return gn_err_set(e, GN_EIO, "%s: write failed", path);
    return 0;
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double gn_export_gltf_eval(const gn_fit_result *r, const double i[3], const double o[3])
{
    gl x;
    gl_of(r, &x);
    if (i[2] == 0 || o[2] == 0)
        return 0.0;
    /* double-sided: evaluate with the normal facing the viewer */
    double V[3] = {o[0], o[1], fabs(o[2])}, L[3] = {i[0], i[1], o[2] > 0 ? i[2] : -i[2]};
    int reflect = L[2] > 0;
    double Lm[3] = {L[0], L[1], fabs(L[2])}; /* mirrored light for the transmission lobe */
    double H[3] = {V[0] + Lm[0], V[1] + Lm[1], V[2] + Lm[2]}, n = sqrt(dot3(H, H));
    for (int k = 0; k < 3; k++)
        H[k] /= n;
    double vh = fabs(dot3(V, H));
    double F = x.spec * gn_x_schlick(x.f0, vh);
    double lobe = gn_x_ggx_d(H, x.alpha) * gn_x_g1(V, x.alpha) * gn_x_g1(Lm, x.alpha) /
                  (4 * fabs(V[2]) * fabs(Lm[2]));
    double diff = x.base / M_PI;
    if (reflect)
        return (1 - F) * (1 - x.trans) * (1 - x.dtrans) * diff + F * lobe;
    return (1 - F) * (x.trans * lobe + (1 - x.trans) * x.dtrans * diff);
}
