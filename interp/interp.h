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
    gn_isym symmetry;        /* default AUTO */
    double grazing_cull_deg; /* drop samples with θo beyond 90 − this (default 0: none) */
    int nthreads;            /* ≤ 0: online CPUs, at most 8 */
    gn_interp_progress_fn progress;
    void *progress_ctx;
} gn_interp_opts;

void gn_interp_opts_default(gn_interp_opts *o);

typedef struct gn_interp_stats {
    double seconds, seconds_lobes, seconds_mesh, seconds_plans;
    long peak_rss_kb;
    gn_isym symmetry;                     /* as detected or forced */
    size_t nincident;                     /* incident directions (after merging repeats) */
    size_t nlobes;                        /* total over all incident directions and sides */
    size_t nvertices, nedges, ntriangles; /* of the mesh, symmetry copies included */
    double theta_i_max_deg;               /* most grazing measured incidence */
    int synthesized_normal;               /* 1: normal incidence was filled, not measured */
    double fit_rel_rms;                   /* lobes vs the samples they were fitted to */
    char notes[8][160];                   /* extrapolation, merges, culls — one line each */
    int nnotes;
} gn_interp_stats;

/* Build the interpolant from d (weights set by gn_fit_data_weights or here; held-out samples
 * are left out of the fit). st may be NULL. */
int gn_interp_build(const gn_fit_data *d, const gn_interp_opts *o, gn_interp **out,
                    gn_interp_stats *st, gn_err *e);
void gn_interp_free(gn_interp *ip);

/* f(i, o) in sr⁻¹, pab-opto frame; 0 for a component that was not measured. Thread-safe.
 * Reciprocal where the physics is: reflection (i, o on one side) is
 * (c(i)·f̂(i,o) + c(o)·f̂(o,i)) / (c(i) + c(o)) of the displacement interpolation f̂ (not
 * reciprocal by itself: its lobes are advected along the incident direction only),
 * weighted by the confidence c(x) = cos⁴θx/(1°² + d(x)²) in f̂ with x incident, d(x) the
 * angle from x to the nearest measured incidence — so a pair with i measured keeps nearly
 * the as-measured f̂(i,o), and the less grazing incidence counts more; bitwise equal in
 * both argument orders. gn_interp_albedo integrates the as-built f̂(i, ·).
 * Past the most grazing exit angle of the data an incidence was fitted to, f̂ is capped at
 * its value at that angle with the same azimuth (the lobes' tails alone, divided by
 * |cos θo|, would rise toward the horizon); so are the slices and tables below.
 * Transmission is f̂(i, o) as measured, light from i's side: Helmholtz reciprocity across
 * an interface relates f_t(i,o)/η_o² to f_t(o,i)/η_i², and the back side's transmission
 * is a measurement of its own, so nothing is averaged. */
double gn_interp_eval(const gn_interp *ip, const double i[3], const double o[3]);

/* A gn_bsdf_src for ip with the slice fast path (the displaced lobes for one incident
 * direction computed once). The frame is rotated about z by rot_deg first (90 − upphi for
 * RADIANCE's XML frame: src's vectors are in the rotated frame). eval is gn_interp_eval.
 * slice_eval is its transmission to rounding (a lookup in the slice's displaced lobes); its
 * reflection on an isotropic side is the same reciprocal formula with both forward terms
 * blended linearly between as-built slices every 0.5° of θ (bitwise reciprocal, cheap),
 * which is within a few per cent of eval where the peak is sharp (3.3 % worst over 40,000
 * random o at the six measured θi of the walter-iso interpolant, at θi 75°, θo 60°), and on other
 * sides the reversed term is one displacement interpolation at o. */
void gn_interp_src(const gn_interp *ip, double rot_deg, gn_bsdf_src *src);

/* For a source made by gn_interp_src: the as-built (forward, not symmetrised) values
 * f̂(i, o) at the centres of res × res Shirley–Chiu cells (gn_sc_square_to_disk of
 * ((a + ½)/res, (b + ½)/res), o = (d, ±√(1 − |d|²)) in src's frame) of each out
 * hemisphere, out[(h·res + a)·res + b] with h 0 for o·z > 0; each lobe is added (in
 * float, four cells at a time) to the cells where it is above 1e-4 of its peak and inside
 * its cut-off cap, not every lobe to every cell: in DSF units a cell can lack a few 1e-4
 * of the DSF's peak against gn_interp_eval's forward term. The tabulators of an
 * isotropic interpolant (post/srccache.c) store these and symmetrise at lookup. Returns 0,
 * GN_EINVAL for another source or res < 2, GN_ENOMEM. Thread-safe. */
int gn_interp_src_table(const gn_bsdf_src *src, const double i[3], int res, float *out);

/* Table layouts: GN_TAB_PROJECTED, the cells above (the disk point is o's (x, y): equal
 * projected solid angle, ≈ 0.5° cells at the pole for res 256 but ≈ 4° of θ at θ 83°);
 * GN_TAB_EQUAL_AREA, the disk point o's (x, y)/√(1 + |z|) (equal solid angle: ≈ 0.7° at
 * the pole, ≈ 0.85° at 83°, ≈ 0.9° at the rim). */
#define GN_TAB_PROJECTED 0
#define GN_TAB_EQUAL_AREA 1
/* GN_TAB_EA_REFL: the out hemisphere on i's side (reflection) equal-area, the other
 * (transmission, whose refracted peak is narrowest near the back pole) projected */
#define GN_TAB_EA_REFL 2
/* The centre of cell (a, b) of a res × res table in layout map (GN_TAB_PROJECTED or
 * GN_TAB_EQUAL_AREA), on the upper hemisphere (the lower one's: z negated). */
void gn_interp_table_cell(int map, int res, int a, int b, double d[3]);
/* gn_interp_src_table with the cells of layout map (GN_EINVAL for another). */
int gn_interp_src_table_map(const gn_bsdf_src *src, const double i[3], int res, int map,
                            float *out);
/* For such a source: the confidence c(i) of gn_interp_eval's reciprocal weighting (i in
 * src's frame), for tabulators that symmetrise their own tables the same way. 0 or
 * GN_EINVAL for another source. */
int gn_interp_src_conf(const gn_bsdf_src *src, const double i[3], double *conf);

/* Which components were measured: bit gn_part (GN_PART_RF …) set. */
unsigned gn_interp_parts(const gn_interp *ip);
gn_isym gn_interp_symmetry(const gn_interp *ip);

/* Directional albedo of the interpolant for light from i: R (i's side) and T (other side),
 * by quadrature of its lobes (the forward DSF, without the cap past the data's edge, which
 * can only lower it). */
void gn_interp_albedo(const gn_interp *ip, const double i[3], double *R, double *T);

/* A versioned binary file; load checks magic, version, sizes and reports file:offset. */
int gn_interp_save(const gn_interp *ip, const char *path, gn_err *e);
int gn_interp_load(const char *path, gn_interp **ip, gn_err *e);

#endif
