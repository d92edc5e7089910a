/* export.h — the export module's one public header: renderer exports of any
 * representation of a BSDF — a Walter fit (fit.h's result) or a tensor-tree / Klems XML
 * file (bsdf.h's reader) — for RADIANCE, Mitsuba 3, pbrt-v4 and glTF 2.0. Each target gets
 * its own file names, never shared with another target (see gn_export_write), and each
 * export lists what its target cannot represent (in the files and in the notes). The
 * Walter exports are re-evaluated in C with the target's own conventions
 * (gn_export_eval), so tests compare what a renderer would compute with the fit.
 *
 * Depends on bsdf/ (models, tensor-tree builder, XML) and on fit/ for gn_fit_result only. */
#ifndef GN_EXPORT_H
#define GN_EXPORT_H

#include "base.h"
#include "bsdf.h"
#include "fit.h"

#include <stddef.h>

typedef enum gn_export_target {
    GN_EXPORT_RADIANCE = 0, /* BSDF material (.rad) + its tensor tree (.radiance.xml) + .cal */
    GN_EXPORT_MITSUBA = 1,  /* Mitsuba 3 scene-description BSDF (.mitsuba.xml) */
    GN_EXPORT_PBRT = 2,     /* pbrt-v4 named materials (.pbrt) */
    GN_EXPORT_GLTF = 3,     /* glTF 2.0 asset (.gltf): a quad with the material */
} gn_export_target;

#define GN_EXPORT_NTARGETS 4

/* "radiance", "mitsuba", "pbrt", "gltf". */
int gn_export_target_from_name(const char *name, gn_export_target *t, gn_err *e);
const char *gn_export_target_name(gn_export_target t);

/* What is exported. */
typedef enum gn_export_kind {
    GN_EXPORT_FIT = 1, /* a Walter fit */
    GN_EXPORT_XML = 2, /* an LBNL/RADIANCE XML file: tensor tree (TT3/TT4) or Klems */
} gn_export_kind;

typedef struct gn_export_repr {
    gn_export_kind kind;
    const gn_fit_result *fit; /* FIT */
    const char *xml_path;     /* XML: the file (read and checked with gn_bxml_read) */
} gn_export_repr;

/* 1 when target t can load representation kind k: a fit goes everywhere; an XML file only
 * to RADIANCE (Mitsuba 3, pbrt-v4 and glTF have no loader for LBNL/RADIANCE XML). */
int gn_export_supports(gn_export_kind k, gn_export_target t);

/* Options of the RADIANCE export of a fit, whose tensor tree is built here
 * (gn_ttree_build on the fit's specular parts; the Lambert parts are the material's
 * diffuse arguments). */
typedef struct gn_export_opts {
    unsigned parts;        /* components exported (bits 1u << gn_part, like the tree's; 0 or
                              0xF: all): every writer omits the others (export/README.md says
                              what each target can leave out) */
    double tree_budget;    /* relative RMS of the tree against the fit (default 0.05), measured
                              by the export on random direction pairs; met within
                              tree_max_bytes when possible (see gn_export_files.tree) */
    size_t tree_max_bytes; /* bound on each component's text (default 440000; 0: none) */
    int tree_max_lg;       /* deepest tree level (side 2^lg; 0: the builder's, 10 for TT3) */
    int nthreads;          /* ≤ 0: online CPUs, at most 8 */
    void (*progress)(void *ctx, double frac); /* tree build, rising to 1 per component */
    void *progress_ctx;
} gn_export_opts;

void gn_export_opts_default(gn_export_opts *o);

#define GN_EXPORT_MAX_FILES 3

/* The files an export wrote, names relative to its directory, the main file last (the
 * .rad for RADIANCE). n == 0: nothing written (the target cannot load the representation;
 * the notes say why). */
/* What the RADIANCE export of a fit made of its tensor tree (built = 0 otherwise): the
 * worst component's relative RMS against the fit's specular part, the budget, whether it
 * was met, the total text bytes and the largest component's, and a one-line summary
 * ("tensor tree: budget 0.05 missed by 0.021 (error 0.071) at 439812 bytes (cap 440000 per
 * component)" or "tensor tree: error 0.041 meets budget 0.05 at 120345 bytes"). */
typedef struct gn_export_tree_info {
    int built, met;
    double error, budget;
    size_t bytes, max_component_bytes, cap;
    char line[256];
} gn_export_tree_info;

typedef struct gn_export_files {
    int n;
    char name[GN_EXPORT_MAX_FILES][256];
    gn_export_tree_info tree;
} gn_export_files;

/* Write the export of r for target t into dir with file names built on base:
 *   RADIANCE  <base>.cal (the fit's specular parts as a function; documentation, and the
 *             input of bsdf2ttree -f if a user wants another resolution),
 *             <base>.radiance.xml (fit: the tensor tree built here; XML: a copy of the
 *             file), <base>.rad (void BSDF <base> 6 0 <base>.radiance.xml 0 0 1 . 0 9
 *             with the Lambert parts as diffuse arguments — 3 or 6 when the export wants
 *             no transmission, see o->parts; XML: 0 real arguments)
 *   MITSUBA   <base>.mitsuba.xml         PBRT  <base>.pbrt         GLTF  <base>.gltf
 * No two targets share a name. The list of what the target cannot represent goes into the
 * files as comments/extras and into *notes (malloc'd text, one item a line; notes may be
 * NULL). files may be NULL; o NULL: defaults. An XML representation for a target that
 * cannot load it writes nothing, returns 0 with files->n = 0 and says so in the notes. */
int gn_export_repr_write(const gn_export_repr *r, gn_export_target t, const char *dir,
                         const char *base, const gn_export_opts *o, gn_export_files *files,
                         char **notes, gn_err *e);

/* gn_export_repr_write of a fit with default options. */
int gn_export_write(const gn_fit_result *r, gn_export_target t, const char *dir, const char *base,
                    char **notes, gn_err *e);

/* The exported material's BSDF f(i, o) in sr⁻¹, evaluated in C with the target's own
 * conventions (Mitsuba: eval() returns f·|cos θo| and this divides it back; pbrt: the
 * roughness as written with remaproughness false, exact Fresnel, height-correlated G,
 * 1/η² radiance scaling; glTF: thin-walled mirrored lobe with α = roughness²; RADIANCE:
 * the generated .cal's formula plus the material's Lambert arguments — the tensor tree
 * itself is read back with gn_bxml_read / gn_bxml_eval). */
double gn_export_eval(const gn_fit_result *r, gn_export_target t, const double i[3],
                      const double o[3]);

/* gn_export_eval of the export written with opts.parts = parts (0: all): what the export
 * omits evaluates to 0 where the target can omit it (export/README.md lists what it
 * cannot). */
double gn_export_eval_parts(const gn_fit_result *r, gn_export_target t, unsigned parts,
                            const double i[3], const double o[3]);

#endif
