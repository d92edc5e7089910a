/* interp.h — the interp module's one public header: Ward, Kurt & Bonneel 2014
 * interpolation of sparse, irregular measured incident directions into a complete BSDF.
 * Per incident direction the DSF is represented by lobes (fitted, then refined), the
 * incident directions are joined by a spherical Delaunay triangulation (with symmetry
 * copies), each edge carries an exact earth mover's transport plan between the lobes of
 * its two vertices, and a query inside a triangle is a displacement interpolation along
 * those plans. Outside the measured θi range it extrapolates toward grazing and says so.
 *
 * Directions follow bsdf.h in the pab-opto frame (DESIGN.md §3): unit vectors pointing
 * away from the surface, +z the front normal. Input is a gn_fit_data (Mountain files or a
 * normalised run of the session database, fit.h loads both). */
#ifndef GN_INTERP_H
#define GN_INTERP_H

#include "base.h"
#include "bsdf.h"
#include "fit.h"

#include <stddef.h>

typedef struct gn_interp gn_interp;

/* Symmetry of the incident set (notes/interp.md §1.1), detected from the incident φ with
 * tolerances unless forced. */
typedef enum gn_isym {
    GN_SYM_AUTO = -1,
    GN_SYM_ISO = 0,   /* all φi equal: f depends on θi, θo, φo − φi */
    GN_SYM_QUAD = 1,  /* one quadrant measured, mirrored about x and y */
    GN_SYM_BILAT = 2, /* two adjacent quadrants, mirrored about one axis */
    GN_SYM_UP = 3,    /* f(φi, φo) = f(φi + 180°, φo + 180°) */
    GN_SYM_ANISO = 4, /* full circle measured, no symmetry used */
} gn_isym;

/* "auto", "isotropic", "quadrilateral", "bilateral", "up", "anisotropic". */
int gn_symmetry_from_name(const char *name, gn_isym *s, gn_err *e);
const char *gn_symmetry_name(gn_isym s);

typedef void (*gn_interp_progress_fn)(void *ctx, const char *stage, double frac);

typedef struct gn_interp_opts {
    gn_isym symmetry;    /* default AUTO */
    double grazing_cull_deg; /* drop samples with θo beyond 90 − this (default 0: none) */
    int nthreads;            /* ≤ 0: online CPUs, at most 8 */
    gn_interp_progress_fn progress;
    void *progress_ctx;
} gn_interp_opts;

void gn_interp_opts_default(gn_interp_opts *o);

typedef struct gn_interp_stats {
    double seconds, seconds_lobes, seconds_mesh, seconds_plans;
    long peak_rss_kb;
    gn_isym symmetry;      /* as detected or forced */
    size_t nincident;          /* incident directions (after merging repeats) */
    size_t nlobes;             /* total over all incident directions and sides */
    size_t nvertices, nedges, ntriangles; /* of the mesh, symmetry copies included */
    double theta_i_max_deg;    /* most grazing measured incidence */
    int synthesized_normal;    /* 1: normal incidence was filled, not measured */
    double fit_rel_rms;        /* lobes vs the samples they were fitted to */
    char notes[8][160];        /* extrapolation, merges, culls — one line each */
    int nnotes;
} gn_interp_stats;

/* Build the interpolant from d (weights set by gn_fit_data_weights or here; held-out samples
 * are left out of the fit). st may be NULL. */
int gn_interp_build(const gn_fit_data *d, const gn_interp_opts *o, gn_interp **out,
                    gn_interp_stats *st, gn_err *e);
void gn_interp_free(gn_interp *ip);

/* f(i, o) in sr⁻¹, pab-opto frame; 0 for a component that was not measured. Thread-safe. */
double gn_interp_eval(const gn_interp *ip, const double i[3], const double o[3]);

/* A gn_bsdf_src for ip with the slice fast path (the displaced lobes for one incident
 * direction computed once). The frame is rotated about z by rot_deg first (90 − upphi for
 * RADIANCE's XML frame: src's vectors are in the rotated frame). */
void gn_interp_src(const gn_interp *ip, double rot_deg, gn_bsdf_src *src);

/* Which components were measured: bit gn_part (GN_PART_RF …) set. */
unsigned gn_interp_parts(const gn_interp *ip);
gn_isym gn_interp_symmetry(const gn_interp *ip);

/* Directional albedo of the interpolant for light from i: R (i's side) and T (other side),
 * by quadrature of its lobes. */
void gn_interp_albedo(const gn_interp *ip, const double i[3], double *R, double *T);

/* A versioned binary file; load checks magic, version, sizes and reports file:offset. */
int gn_interp_save(const gn_interp *ip, const char *path, gn_err *e);
int gn_interp_load(const char *path, gn_interp **ip, gn_err *e);

#endif
