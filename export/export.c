/* export.c — what the renderer exports share: target names, the dispatch of
 * gn_export_repr_write / gn_export_eval over representations and targets, the notes text
 * ("not representable" lists), the written-file list, and the
 * microfacet pieces in the renderers' terms (GGX D, separable G1, Smith Λ, exact dielectric
 * Fresnel, Schlick), written independently of bsdf/ so the re-evaluation of each export is a
 * check of the export, not a repeat of the fit's code. */
#include "internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const target_names[] = {"radiance", "mitsuba", "pbrt", "gltf"};

int gn_export_target_from_name(const char *name, gn_export_target *t, gn_err *e)
{
    for (int k = 0; k < 4; k++)
        if (strcmp(name, target_names[k]) == 0) {
            *t = (gn_export_target)k;
            return 0;
        }
    return gn_err_set(e, GN_EINVAL, "unknown export '%s' (radiance, mitsuba, pbrt, gltf)", name);
}

const char *gn_export_target_name(gn_export_target t)
{
    return t >= 0 && t <= GN_EXPORT_GLTF ? target_names[t] : "?";
}

void gn_text_add(gn_text *t, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (n < 0)
        return;
    if ((size_t)n >= sizeof buf)
        n = sizeof buf - 1;
    if (t->n + (size_t)n + 1 > t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 1024;
        while (cap < t->n + (size_t)n + 1)
            cap *= 2;
        char *s = realloc(t->s, cap);
        if (!s)
            return;
        t->s = s;
        t->cap = cap;
    }
    memcpy(t->s + t->n, buf, (size_t)n + 1);
    t->n += (size_t)n;
}

int gn_export_name(const char *dir, const char *base, const char *suffix, char *path, size_t n,
                   gn_export_files *files, gn_err *e)
{
    int k = snprintf(path, n, "%s/%s%s", dir, base, suffix);
    if (k < 0 || (size_t)k >= n)
        return gn_err_set(e, GN_EINVAL, "export: %s/%s%s: path too long", dir, base, suffix);
    if (files) {
        if (files->n >= GN_EXPORT_MAX_FILES ||
            snprintf(files->name[files->n], sizeof files->name[0], "%s%s", base, suffix) >=
                (int)sizeof files->name[0])
            return gn_err_set(e, GN_EINVAL, "export: %s%s: file name too long", base, suffix);
        files->n++;
    }
    return 0;
}

void gn_export_opts_default(gn_export_opts *o)
{
    memset(o, 0, sizeof *o);
    o->parts = 0xFu;
    o->tree_budget = 0.05;
    o->tree_max_bytes = 440000;
}

int gn_export_supports(gn_export_kind k, gn_export_target t)
{
    if (t < 0 || t >= GN_EXPORT_NTARGETS)
        return 0;
    return k == GN_EXPORT_FIT || (k == GN_EXPORT_XML && t == GN_EXPORT_RADIANCE);
}

/* Why a target cannot load an XML file (the note of an XML export it does not write). */
static const char *xml_unsupported(gn_export_target t)
{
    switch (t) {
    case GN_EXPORT_MITSUBA:
        return "Mitsuba 3 has no loader for LBNL/RADIANCE XML (tensor tree or Klems); its "
               "'measured' plugin reads the RGL .bsdf format only: nothing written (export the "
               "Walter fit for Mitsuba)";
    case GN_EXPORT_PBRT:
        return "pbrt-v4 has no loader for LBNL/RADIANCE XML (tensor tree or Klems); its "
               "'measured' material reads the RGL .bsdf format only: nothing written (export "
               "the Walter fit for pbrt)";
    case GN_EXPORT_GLTF:
        return "glTF 2.0 has no tabulated-BSDF material: nothing written (export the Walter "
               "fit for glTF)";
    default:
        return "target cannot load the XML: nothing written";
    }
}

int gn_export_repr_write(const gn_export_repr *r, gn_export_target t, const char *dir,
                         const char *base, const gn_export_opts *o, gn_export_files *files,
                         char **notes, gn_err *e)
{
    gn_text nt = {NULL, 0, 0};
    gn_export_opts def;
    if (!o) {
        gn_export_opts_default(&def);
        o = &def;
    }
    gn_export_files fl;
    if (!files)
        files = &fl;
    memset(files, 0, sizeof *files);
    unsigned parts = gn_x_parts(o->parts);
    int rc = 0;
    if (t < 0 || t >= GN_EXPORT_NTARGETS)
        rc = gn_err_set(e, GN_EINVAL, "export: unknown target %d", (int)t);
    else if (r->kind == GN_EXPORT_FIT && r->fit) {
        switch (t) {
        case GN_EXPORT_RADIANCE:
            rc = gn_export_radiance(r->fit, dir, base, o, files, &nt, e);
            break;
        case GN_EXPORT_MITSUBA:
            rc = gn_export_mitsuba(r->fit, dir, base, parts, files, &nt, e);
            break;
        case GN_EXPORT_PBRT:
            rc = gn_export_pbrt(r->fit, dir, base, parts, files, &nt, e);
            break;
        case GN_EXPORT_GLTF:
            rc = gn_export_gltf(r->fit, dir, base, parts, files, &nt, e);
            break;
        }
    } else if (r->kind == GN_EXPORT_XML && r->xml_path) {
        if (t == GN_EXPORT_RADIANCE)
            rc = gn_export_radiance_xml(r->xml_path, dir, base, files, &nt, e);
        else
            gn_text_add(&nt, "- %s\n", xml_unsupported(t));
    } else {
        rc = gn_err_set(e, GN_EINVAL, "export %s: no representation given",
                        gn_export_target_name(t));
    }
    if (notes)
        *notes = nt.s;
    else
        free(nt.s);
    return rc;
}

int gn_export_write(const gn_fit_result *r, gn_export_target t, const char *dir,
                    const char *base, char **notes, gn_err *e)
{
    gn_export_repr x = {GN_EXPORT_FIT, r, NULL};
    return gn_export_repr_write(&x, t, dir, base, NULL, NULL, notes, e);
}

double gn_export_eval(const gn_fit_result *r, gn_export_target t, const double i[3],
                      const double o[3])
{
    return gn_export_eval_parts(r, t, 0xFu, i, o);
}

double gn_export_eval_parts(const gn_fit_result *r, gn_export_target t, unsigned parts,
                            const double i[3], const double o[3])
{
    parts = gn_x_parts(parts);
    switch (t) {
    case GN_EXPORT_RADIANCE:
        return gn_export_radiance_eval(r, parts, i, o);
    case GN_EXPORT_MITSUBA:
        return gn_export_mitsuba_eval(r, parts, i, o);
    case GN_EXPORT_PBRT:
        return gn_export_pbrt_eval(r, parts, i, o);
    case GN_EXPORT_GLTF:
        return gn_export_gltf_eval(r, parts, i, o);
    }
    return 0.0;
}

double gn_x_ggx_d(const double m[3], double a)
{
    if (!(m[2] > 0))
        return 0.0;
    double t = m[0] * m[0] + m[1] * m[1] + a * a * m[2] * m[2];
    return a * a / (M_PI * t * t);
}

double gn_x_g1(const double v[3], double a)
{
    double c2 = v[2] * v[2], s2 = v[0] * v[0] + v[1] * v[1];
    if (!(c2 > 0))
        return 0.0;
    return 2.0 / (1.0 + sqrt(1.0 + a * a * s2 / c2));
}

double gn_x_lambda(const double v[3], double a)
{
    double c2 = v[2] * v[2], s2 = v[0] * v[0] + v[1] * v[1];
    if (!(c2 > 0))
        return HUGE_VAL;
    return 0.5 * (sqrt(1.0 + a * a * s2 / c2) - 1.0);
}

double gn_x_fresnel(double ci, double eta)
{
    if (ci < 0) {
        eta = 1.0 / eta;
        ci = -ci;
    }
    double s2t = (1.0 - ci * ci) / (eta * eta);
    if (s2t >= 1.0)
        return 1.0;
    double ct = sqrt(1.0 - s2t);
    double rpa = (eta * ci - ct) / (eta * ci + ct), rpe = (ci - eta * ct) / (ci + eta * ct);
    return 0.5 * (rpa * rpa + rpe * rpe);
}

double gn_x_schlick(double f0, double c)
{
    double t = 1.0 - c, t2 = t * t;
    return f0 + (1.0 - f0) * t2 * t2 * t;
}
