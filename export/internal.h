/* internal.h — private to export/ (not included by export.h): the notes text, the list of
 * written files, the microfacet pieces in the renderers' own terms, and the per-target
 * writers and evaluators that export.c dispatches to. */
#ifndef GN_EXPORT_INTERNAL_H
#define GN_EXPORT_INTERNAL_H

#include "export.h"

#include <math.h>
#include <stdio.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* A growing text (notes lists); failures only drop text. */
typedef struct gn_text {
    char *s;
    size_t n, cap;
} gn_text;
void gn_text_add(gn_text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Build "<dir>/<base><suffix>" into path (n bytes) and record "<base><suffix>" in files
 * (may be NULL). GN_EINVAL when a name does not fit. */
int gn_export_name(const char *dir, const char *base, const char *suffix, char *path, size_t n,
                   gn_export_files *files, gn_err *e);

/* Microfacet pieces in the renderers' own terms, written independently of bsdf/ so that
 * the re-evaluation checks the exports rather than repeating the fit's code:
 * isotropic GGX D(m) for unit m (mz > 0), Smith G1 of the uncorrelated (separable) form
 * 2/(1 + √(1 + α² tan²θ)), Smith Λ (height-correlated G = 1/(1 + Λ(i) + Λ(o))), the exact
 * unpolarised dielectric Fresnel reflectance for cos θ on the side of relative index eta
 * (1 on total internal reflection), and Schlick. */
double gn_x_ggx_d(const double m[3], double a);
double gn_x_g1(const double v[3], double a);
double gn_x_lambda(const double v[3], double a);
double gn_x_fresnel(double cos_i, double eta);
double gn_x_schlick(double f0, double c);

/* The component bits (gn_part) of a parts mask: 0 means all four. */
#define GN_X_RF (1u << GN_PART_RF)
#define GN_X_RB (1u << GN_PART_RB)
#define GN_X_TF (1u << GN_PART_TF)
#define GN_X_TB (1u << GN_PART_TB)
#define GN_X_R (GN_X_RF | GN_X_RB)
#define GN_X_T (GN_X_TF | GN_X_TB)
static inline unsigned gn_x_parts(unsigned parts)
{
    parts &= 0xFu;
    return parts ? parts : 0xFu;
}

/* The component a pair (i towards the light, o towards the viewer) belongs to, as a bit:
 * same side → reflection (front: light in front), else transmission (front: light in
 * front); 0 for a grazing pair. */
static inline unsigned gn_x_part_of(const double i[3], const double o[3])
{
    if (i[2] == 0 || o[2] == 0)
        return 0;
    if (i[2] * o[2] > 0)
        return i[2] > 0 ? GN_X_RF : GN_X_RB;
    return i[2] > 0 ? GN_X_TF : GN_X_TB;
}

/* Per target: write the files of a fit holding only the components parts (bits, already
 * through gn_x_parts), and evaluate f(i, o) in sr⁻¹ with the target's formulas. */
int gn_export_radiance(const gn_fit_result *r, const char *dir, const char *base,
                       const gn_export_opts *o, gn_export_files *files, gn_text *nt, gn_err *e);
double gn_export_radiance_eval(const gn_fit_result *r, unsigned parts, const double i[3],
                               const double o[3]);
int gn_export_mitsuba(const gn_fit_result *r, const char *dir, const char *base, unsigned parts,
                      gn_export_files *files, gn_text *nt, gn_err *e);
double gn_export_mitsuba_eval(const gn_fit_result *r, unsigned parts, const double i[3],
                              const double o[3]);
int gn_export_pbrt(const gn_fit_result *r, const char *dir, const char *base, unsigned parts,
                   gn_export_files *files, gn_text *nt, gn_err *e);
double gn_export_pbrt_eval(const gn_fit_result *r, unsigned parts, const double i[3],
                           const double o[3]);
int gn_export_gltf(const gn_fit_result *r, const char *dir, const char *base, unsigned parts,
                   gn_export_files *files, gn_text *nt, gn_err *e);
double gn_export_gltf_eval(const gn_fit_result *r, unsigned parts, const double i[3],
                           const double o[3]);

/* export_radiance_tree.c: the tensor tree of a fit's specular parts (Lambert parts left
 * to the material) for the components o->parts, written as an XML file at path; what it
 * made (error, bytes, budget met or missed) into *ti. */
int gn_export_radiance_tree(const gn_fit_result *r, const char *path, const gn_export_opts *o,
                            gn_export_tree_info *ti, gn_text *nt, gn_err *e);

/* export_xml.c: a tensor-tree / Klems XML file for RADIANCE: checked with the reader,
 * copied to <base>.radiance.xml, referenced by <base>.rad. */
int gn_export_radiance_xml(const char *xml_path, const char *dir, const char *base,
                           gn_export_files *files, gn_text *nt, gn_err *e);

/* The material line shared by both RADIANCE exports: "void BSDF <base>\n6 0 <xml> 0 0 1 .\n0\n"
 * followed by the diffuse arguments (nd = 0 or 9 values). */
void gn_export_rad_material(FILE *f, const char *base, const char *xml_name, int nd,
                            const double *diffuse);

#endif
