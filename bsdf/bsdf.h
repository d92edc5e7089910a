/* bsdf.h — the bsdf module's one public header: direction and angle conventions
 * (pab-opto, RADIANCE XML frame, front/back naming), GGX primitives, the Walter 2007
 * family of models written as a linear basis (physical χ⁺ form, RADIANCE
 * WalterBSDF.cal form, thin-sheet lobe, anisotropic GGX reflection, Lambert),
 * directional albedo by quadrature, and visible-normal importance sampling.
 * Pure C + libm, double precision. The fit (fit/) projects the linear coefficients
 * out; the simulator (sim/) evaluates and samples the same models.
 *
 * Frame (DESIGN.md §3): +z is the front normal, both directions are unit vectors that
 * point AWAY from the surface; i is the direction towards the light, o towards the
 * detector. iz·oz > 0 is reflection, iz·oz < 0 transmission, iz·oz == 0 (a direction
 * exactly in the surface plane) has value 0 in every model. */
#ifndef GN_BSDF_H
#define GN_BSDF_H

#include "base.h"

#include <stddef.h>
#include <stdint.h>

/* ------------------------------------------------------------------ directions */

/* pab-opto angles (degrees) → unit vector: θ 0–180 from +z (θ > 90 is the back side),
 * φ counter-clockwise from +x seen from the front. Exact at multiples of 90°
 * (θ = 90 gives z == 0, θ = 180 gives (0,0,−1)). */
void gn_dir_from_pab(double theta_deg, double phi_deg, double v[3]);

/* Vector (any non-zero length) → pab-opto angles: θ ∈ [0,180], φ ∈ [0,360);
 * φ = 0 on the poles. */
void gn_dir_to_pab(const double v[3], double *theta_deg, double *phi_deg);

/* RADIANCE XML frame: +z front, +y "up": φ_radiance = φ + 90° − upphi, wrapped to
 * [0,360); and back. */
double gn_phi_pab_to_radiance(double phi_deg, double upphi_deg);
double gn_phi_radiance_to_pab(double phi_radiance_deg, double upphi_deg);

/* The same as a rotation about z of a vector (out may alias v). */
void gn_dir_pab_to_radiance(const double v[3], double upphi_deg, double out[3]);
void gn_dir_radiance_to_pab(const double v[3], double upphi_deg, double out[3]);

/* Which BSDF component a direction pair belongs to, in RADIANCE's naming
 * (src/common/bsdf.c SDevalBSDF: "front" means z > 0): rf = i and o front, rb = both
 * back, tf = i front and o back, tb = i back and o front. */
typedef enum gn_part {
    GN_PART_RF = 0,
    GN_PART_RB = 1,
    GN_PART_TF = 2,
    GN_PART_TB = 3,
} gn_part;

gn_part gn_part_of(const double i[3], const double o[3]);

/* "rf", "rb", "tf", "tb". */
const char *gn_part_name(gn_part p);

/* The LBNL XML WavelengthDataDirection that RADIANCE loads into part p; front/back are
 * reversed w.r.t. WINDOW: rf ↔ "Reflection Back", rb ↔ "Reflection Front",
 * tf ↔ "Transmission Back", tb ↔ "Transmission Front". */
const char *gn_part_xml_name(gn_part p);

/* ------------------------------------------------------------------ GGX */

/* Anisotropic GGX NDF for a unit half vector h (even in h, axes x and y):
 * D = 1/(π αx αy ((hx/αx)² + (hy/αy)² + hz²)²), written in components so that it
 * keeps full relative precision down to α = 1e-4 and beyond. */
double gn_ggx_d(const double h[3], double ax, double ay);

/* Smith visibility G1(v)/|vz| = 2/(|vz| + √(vz² + αx²vx² + αy²vy²)), finite at vz = 0
 * (no χ⁺: callers apply the microfacet side condition). */
double gn_ggx_vis(const double v[3], double ax, double ay);

/* Smith G1(v) = |vz|·gn_ggx_vis(v). */
double gn_ggx_g1(const double v[3], double ax, double ay);

/* Sample a visible normal for v (vz > 0) from (u1, u2) ∈ [0,1)² (Dupuy & Benyoub 2023
 * spherical caps in the stretched frame); h has hz > 0. */
void gn_ggx_sample_vndf(const double v[3], double ax, double ay, double u1, double u2,
                        double h[3]);

/* Density of gn_ggx_sample_vndf w.r.t. the solid angle of h:
 * G1(v)·max(0, v·h)·D(h)/vz (vz > 0, hz > 0). */
double gn_ggx_pdf_vndf(const double v[3], const double h[3], double ax, double ay);

/* ------------------------------------------------------------------ the basis */

/* Model value = Σ_k c[k]·col[k]; columns depend only on the directions and the
 * nonlinear parameters (gn_walter_nl), the coefficients are linear:
 *   GN_COL_KD   1/π for reflection (either side)                      c = kd
 *   GN_COL_RA   GGX reflection with F = 1: D·Vi·Vo/4                  c = ksr·f0r
 *   GN_COL_RB   the same × (1 − i·h)^5                                c = ksr·(1 − f0r)
 *   GN_COL_T    specular transmission with the Schlick factor
 *               1 − (1 − c)^5 (lobe chosen by gn_walter_nl.tlobe)     c = kst·(1 − f0t)
 *   GN_COL_KDT  1/π for transmission (either direction)               c = kdt */
enum {
    GN_COL_KD = 0,
    GN_COL_RA = 1,
    GN_COL_RB = 2,
    GN_COL_T = 3,
    GN_COL_KDT = 4,
    GN_WALTER_NCOL = 5
};

/* The specular transmission lobe (column GN_COL_T). */
typedef enum gn_tlobe {
    GN_TLOBE_NONE = 0,   /* column is 0 */
    /* Walter 2007 refraction, physical form. The interface has index 1 on the front and
     * eta on the back (eta = ηo/ηi of the paper with ηi := 1). Microfacet normal h is
     * −(i + η' o) oriented to +z, χ⁺ on both directions, Schlick at the cosine on the
     * lower-index side, radiance convention (∫ f |cos θo| dωo = transmitted fraction):
     * f = c·(1−(1−cos)^5)·|i·h||o·h|·η'²/|i + η' o|²·D(h)·V(i)·V(o) with η' = eta for
     * light from the front and η' = 1/eta for light from the back. The latter equals
     * f(o,i)/eta², i.e. the generalised reciprocity f(i,o)/n_o² = f(o,i)/n_i² holds
     * exactly (n = 1 front, eta back); it is not symmetric. Evaluated as n_i·i + n_o·o
     * with one fma per component (no rounded 1/eta), which keeps 1e-12 relative accuracy
     * for the 1e-8 rad lobes of α = 1e-4 at eta = 1 + 1e-4. */
    GN_TLOBE_WALTER = 1,
    /* RADIANCE src/cal/cal/WalterBSDF.cal convention: η = eta is tied to i's side
     * (never swapped), ĥ = −(i + η o)/|…| never flipped, no χ⁺, Schlick at the signed
     * i·ĥ, the lobe clamped at 0 (noneg), separable G on the macro cosines, flux form.
     * With light from the front it equals WALTER wherever WALTER > 0 and adds microfacet
     * normals that point below the surface (its D is even in ĥ; WALTER is 0 there):
     * +0.1 %, +3 %, +11 % transmittance at θi 60°, α_t 0.05, 0.3, 0.8. From the back it
     * keeps η (not 1/η); for eta < 1 it is identically 0; not reciprocal. Reflection is
     * identical to the physical form (i·ĥr ≥ 0 always and the G forms coincide). */
    GN_TLOBE_CAL = 2,
    /* Thin-walled sheet (glTF KHR_materials_transmission): GGX reflection lobe of the
     * mirrored outgoing direction, h = normalize(i + (ox, oy, −oz)) (z made
     * positive), f = c·(1 − (1 − i·h)^5)·D(h)·V(i)·V(o)/4 with its own alpha_t.
     * Symmetric under i ↔ o and front ↔ back. eta is not used. */
    GN_TLOBE_THIN = 3,
} gn_tlobe;

/* Nonlinear parameters of the basis. */
typedef struct gn_walter_nl {
    gn_tlobe tlobe;
    double alpha_rx, alpha_ry; /* reflection roughness along x and y (isotropic: equal) */
    double alpha_t;            /* transmission roughness (isotropic) */
    double eta;                /* n_back/n_front; WALTER/CAL only, |eta − 1| ≥ 1e-7 */
} gn_walter_nl;

/* Check nl (alphas finite > 0, eta finite > 0 and not ≈ 1 where used); the message
 * names the field. Returns 0 or GN_EINVAL/GN_ERANGE. */
int gn_walter_nl_check(const gn_walter_nl *nl, gn_err *err);

/* Evaluate the GN_WALTER_NCOL columns at unit directions i, o (pointing away from
 * the surface). Light from the back side: every reflection lobe is the mirror image
 * (z → −z) of the front one, the thin lobe is symmetric, the WALTER lobe uses
 * η' = 1/eta as described above, CAL is evaluated literally. Returns 0, or
 * GN_EINVAL (columns zeroed) when nl fails gn_walter_nl_check. */
int gn_walter_basis(const gn_walter_nl *nl, const double i[3], const double o[3],
                    double col[GN_WALTER_NCOL]);

/* Σ c[k]·col[k]. */
double gn_walter_dot(const double c[GN_WALTER_NCOL], const double col[GN_WALTER_NCOL]);

/* ------------------------------------------------------------------ the paper's parameters */

/* Model families, named as in params.json "model". */
typedef enum gn_model {
    GN_MODEL_WALTER = 0,     /* "walter": Lambert + GGX reflection + WALTER lobe + kdt */
    GN_MODEL_WALTER_CAL = 1, /* "walter-cal": as WalterBSDF.cal (+ kdt, which the file lacks) */
    GN_MODEL_THIN = 2,       /* "thin": Lambert + GGX reflection + THIN lobe + kdt */
    GN_MODEL_ANISO = 3,      /* "aniso": Lambert + GGX reflection (alpha_rx, alpha_ry) + kdt;
                                no specular transmission (kst, f0t, alpha_t, eta unused) */
} gn_model;

/* The paper's parameters (Walter 2007 as used in notes/walter-fit.md). Only
 * η = eta_o/eta_i and kst·(1−f0t) are identifiable. */
typedef struct gn_walter_params {
    gn_model model;
    double kd;                 /* Lambert reflection (albedo) */
    double ksr, f0r, alpha_r;  /* GGX reflection: scale, Schlick f0, roughness */
    double alpha_rx, alpha_ry; /* GN_MODEL_ANISO: roughness along x and y (alpha_r unused) */
    double kst, f0t, alpha_t;  /* specular transmission */
    double eta_i, eta_o;       /* indices on the front (i) and back (o) side */
    double kdt;                /* Lambert transmission (albedo) */
} gn_walter_params;

/* "walter", "walter-cal", "thin", "aniso" ↔ gn_model. */
int gn_model_from_name(const char *name, gn_model *m, gn_err *err);
const char *gn_model_name(gn_model m);

/* A model ready to evaluate: the nonlinear parameters and the linear coefficients. */
typedef struct gn_walter {
    gn_walter_nl nl;
    double c[GN_WALTER_NCOL];
} gn_walter;

/* Split the paper's parameters into nl and c = (kd, ksr·f0r, ksr·(1−f0r),
 * kst·(1−f0t), kdt). Checks ranges; the message names the field. */
int gn_walter_init(gn_walter *m, const gn_walter_params *p, gn_err *err);

/* Model value f(i, o) in sr⁻¹ (0 if m is invalid). */
double gn_walter_value(const gn_walter *m, const double i[3], const double o[3]);

/* Convenience: f(i, o) straight from the paper's parameters. */
int gn_walter_eval(const gn_walter_params *p, const double i[3], const double o[3],
                   double *f, gn_err *err);

/* ------------------------------------------------------------------ albedo */

/* Directional-hemispherical albedo of every column for light from i:
 * R[k] = ∫_{i's side} col_k |cos θo| dωo, T[k] = ∫_{other side} col_k |cos θo| dωo.
 * The Lambert columns are exact (R[KD] = T[KDT] = 1). Each GGX column is written as an
 * expectation over the visible normals of i, ∫ col |cos θo| dωo = E_h[Fresnel factor ·
 * G1(o(h))], and integrated deterministically over the stretched visible-normal lune with
 * the boundaries where o(h) leaves its hemisphere or is totally reflected found in closed
 * form (albedo.c), so narrow peaks cost nothing extra. n nodes per dimension and piece;
 * n ≤ 0 selects 64 (≈ 0.3–1 ms per call). Measured |error| (test_bsdf_energy.c, α ∈
 * [1e-4, 1], θi ≤ 89.9°, both sides, all lobes): n = 32: 3e-5, n = 64: 1.1e-7 (against
 * n = 256); against brute force over o (α ≥ 0.1): 7e-9. GN_TLOBE_CAL is not supported
 * (GN_EINVAL): its back-facing microfacets are outside this parametrisation. */
int gn_walter_albedo_basis(const gn_walter_nl *nl, const double i[3], int n,
                           double R[GN_WALTER_NCOL], double T[GN_WALTER_NCOL]);

/* Σ c·R, Σ c·T for a model. */
int gn_walter_albedo(const gn_walter *m, const double i[3], int n, double *R, double *T);

/* ------------------------------------------------------------------ sampling */

typedef enum gn_lobe {
    GN_LOBE_NONE = -1,     /* no direction (below the horizon, total internal reflection) */
    GN_LOBE_DIFFUSE_R = 0, /* cosine-weighted, i's side */
    GN_LOBE_SPECULAR_R = 1,/* visible normals (alpha_rx, alpha_ry), reflected */
    GN_LOBE_SPECULAR_T = 2,/* visible normals (alpha_t), refracted (WALTER) or reflected
                              and mirrored (THIN) */
    GN_LOBE_DIFFUSE_T = 3, /* cosine-weighted, the other side */
} gn_lobe;

typedef struct gn_bsdf_sample {
    double o[3];  /* sampled direction (unit, away from the surface) */
    double pdf;   /* gn_walter_pdf(m, i, o): density of the whole mixture per sr */
    double f;     /* gn_walter_value(m, i, o) */
    gn_lobe lobe; /* the lobe that produced o; GN_LOBE_NONE: o, pdf, f are 0 */
} gn_bsdf_sample;

/* Draw o for light from i with three uniforms u ∈ [0,1)³: u[0] picks a lobe with
 * probability ∝ its coefficient × a cheap albedo estimate (Fresnel at the macro cosine,
 * floor 0.1 for the transmission lobe), u[1], u[2] drive the lobe. Visible-normal
 * sampling (gn_ggx_sample_vndf) for both specular lobes. Light from the back is
 * sampled in the mirrored frame. Lost samples (lobe NONE) count: the mixture's pdf
 * integrates to the probability of not losing the sample. GN_TLOBE_CAL and all-zero
 * coefficients give GN_EINVAL. */
int gn_walter_sample(const gn_walter *m, const double i[3], const double u[3],
                     gn_bsdf_sample *s);

/* Solid-angle density of gn_walter_sample's o given i (0 where it cannot land). */
double gn_walter_pdf(const gn_walter *m, const double i[3], const double o[3]);

/* ------------------------------------------------------------------ any BSDF as a source */

/* A BSDF to tabulate (tensor trees, Klems) or to query: f(i, o) in sr⁻¹ with i, o unit
 * vectors pointing away from the surface in the frame of the representation being built
 * (for XML: RADIANCE's frame, DESIGN.md §3). eval must be safe to call from several
 * threads at once. The optional slice functions are a fast path for many o at one i:
 * slice_new(ctx, i) returns per-thread state for that incident direction (NULL: fall back
 * to eval), slice_eval(slice, o) = f(i, o) (or the approximation of it that the source's
 * maker documents), slice_free releases it. recip_refl 1 promises that eval(i, o) and
 * eval(o, i) are bitwise equal whenever i and o are on one side (reflection), so the
 * scorers (post/heldout.c) may check that order on probes instead of at every point. */
typedef struct gn_bsdf_src {
    void *ctx;
    double (*eval)(void *ctx, const double i[3], const double o[3]);
    void *(*slice_new)(void *ctx, const double i[3]);
    double (*slice_eval)(void *slice, const double o[3]);
    void (*slice_free)(void *slice);
    int recip_refl;
} gn_bsdf_src;

/* A source that evaluates a gn_walter model (m must outlive src). */
void gn_walter_src(const gn_walter *m, gn_bsdf_src *src);

/* ------------------------------------------------------------------ Shirley–Chiu */

/* The concentric map of RADIANCE's disk2square.c (same orientation and quadrants):
 * a point of the unit disk (x, y) → [0,1)², and its inverse. A direction's disk point is
 * its (x, y) projection, so equal square area is equal projected solid angle. */
void gn_sc_disk_to_square(double x, double y, double sq[2]);
void gn_sc_square_to_disk(double u, double v, double d[2]);

/* ------------------------------------------------------------------ tensor trees */

/* One component (rf, rb, tf or tb) as a RADIANCE tensor tree of rank 3 (isotropic) or 4.
 * Node 0 is the root. Node n is a branch when kid[n] ≥ 0: its 2^rank children are nodes
 * kid[n] … kid[n] + 2^rank − 1, child c covering the upper half of dimension d where bit d
 * of c is set. Otherwise it is a leaf grid of side 2^lg[n] holding 2^(rank·lg[n]) values at
 * val + off[n], in RADIANCE's leaf order: index = Σ_d idx_d·2^(lg·(rank−1−d)) (dimension 0
 * most significant). Values are BSDF in sr⁻¹ (negatives are read as 0). */
typedef struct gn_ttree {
    int rank;
    size_t nnodes, capnodes;
    int32_t *kid;
    uint8_t *lg;
    size_t *off;
    size_t nval, capval;
    float *val;
} gn_ttree;

void gn_ttree_init(gn_ttree *t, int rank);
void gn_ttree_free(gn_ttree *t);

/* Value of the cell holding pos ∈ [0,1)^rank (coordinates clamped into range). */
double gn_ttree_lookup(const gn_ttree *t, const double *pos);

/* RADIANCE's grid position of a direction pair (bsdf_t.c SDqueryTre): TT4 pos[0..1] =
 * disk2square(−in.x, −in.y), pos[2..3] = disk2square(out.x, out.y); TT3 out is first
 * rotated about z by −atan2(−in.y, −in.x), pos[0] = (0.5 − 1e-6) − 0.5·sin θin (RADIANCE's
 * FTINY keeps normal incidence in the lower half), pos[1..2] = disk2square of the rotated
 * out, pos[3] = 0. No side checks here. */
void gn_ttree_pos(int rank, const double in[3], const double out[3], double pos[4]);

/* The tree as RADIANCE ScatteringData text, exactly as gn_bxml_write prints it: a node is
 * "{" + its content + "}", a branch's content its 2^rank children, a leaf's its values in
 * leaf order, each value printed "%.4g" (0 as "0"), tokens separated by one blank.
 * gn_ttree_text returns malloc'd NUL-terminated text (NULL: out of memory) and its length
 * in *len (may be NULL); gn_ttree_text_bytes is that length without building it. */
char *gn_ttree_text(const gn_ttree *t, size_t *len);
size_t gn_ttree_text_bytes(const gn_ttree *t);

/* Parse ScatteringData text of the given rank into t (previous contents freed): blanks,
 * newlines or commas between values, every leaf 2^(rank·k) values, every branch exactly
 * 2^rank children, nothing after the root. Errors name where:line (line0 + the newlines
 * before the problem) and what was expected. */
int gn_ttree_parse(gn_ttree *t, int rank, const char *text, const char *where, int line0,
                   gn_err *e);

/* Build options. The tree is adaptive: it subdivides where the source varies (a narrow
 * lobe is refined to 2^8 per dimension and beyond), merges where it is smooth, and holds
 * cell means (energy kept on narrow peaks), never a dense 2^(rank·max_lg) array. */
typedef struct gn_ttree_opts {
    int rank;            /* 3 or 4 (default 4) */
    int max_lg;          /* deepest level (side 2^max_lg); 0: choose */
    double tolerance;    /* merge tolerance t: a split is kept when it lowers the weighted
                            relative mean-square error by more than t² per 10⁶ bytes of text
                            (0: keep every split that changes a value, i.e. uniform at max_lg
                            where the source varies); < 0: choose to meet error_budget */
    double error_budget; /* relative RMS of tree against source to meet when choosing (0.05) */
    int reciprocal;      /* 1 (default): reflection trees give the same value in both
                            argument orders (exact for TT4, to the budget for TT3) */
    int nthreads;        /* ≤ 0: online CPUs, at most 8 */
    size_t max_bytes;    /* bound on the text size when choosing (0: none); a budget that
                            cannot be met within it gets the least error that fits */
    int deep_lg;         /* local refinement beyond max_lg (0: none): a cell at max_lg or
                            deeper whose samples still vary by more than 35 % of its mean is
                            split on, down to deep_lg (≤ the rank's max_lg cap), where the
                            error warrants — the narrow lobe's cells, not the whole grid */
    int src_reciprocal;  /* 1: the source is reciprocal itself (f(i,o) = f(o,i), e.g. the
                            WKB14 interpolant's reflection): a reciprocal tree evaluates
                            f(i,o) once per sample instead of averaging both orders (half
                            the evaluations); 0 (default): averaged */
    double sample_tolerance; /* the tolerance the sampling (master) tree is built for; 0:
                            the tolerance given, or as the chooser needs (reported in the
                            stats): a tree built with the chooser's tolerance and
                            sample_tolerance equals the chosen tree cell for cell */
    size_t max_master_nodes; /* memory bound: no cell of the sampling tree is split once it
                            holds this many nodes (0: none; default 8·2^20, about 256 MB);
                            the stats say when it was reached */
    void (*progress)(void *ctx, double frac); /* rising fractions up to 1.0; may be called
                                                 from worker threads, one call at a time */
    void *progress_ctx;
    int digits;          /* significant digits the values keep, 2…4 (0: the default, TT4 3,
                            TT3 4; under max_bytes 2 and 3 give less held-out error:
                            bench_ttree rows 12 vs 16, 17 vs 1): the builder rounds to them, so its byte counts are the
                            text's ("%.4g" prints no digit a value does not have) */
    double log_weight; /* weight of the mean squared log error ln²((t + 10⁻³)/(f + 10⁻³))
                          against the relative mean-square error in the builder's split rule
                          and pruning cost, so that leaves do not straddle zero edges and
                          tails (0: off; default from gn_ttree_opts_default) */
} gn_ttree_opts;

void gn_ttree_opts_default(gn_ttree_opts *o);

typedef struct gn_ttree_stats {
    double seconds;
    long peak_rss_kb;
    size_t nodes, leaves, values, text_bytes;
    int max_lg;            /* as chosen */
    double tolerance;      /* as chosen */
    double sample_tolerance; /* the master tree's tolerance (opts.sample_tolerance) */
    size_t evals;          /* source evaluations */
    double est_rel_rms;    /* tree vs source on random direction pairs (not the build's), the
                              worse argument order, per incidence: √(mean over incidences of
                              Σ(t−f)²/Σf²), so that the most grazing peaks do not decide */
    double recip_gap;      /* max relative |f(i,o) − f(o,i)| of the tree over those pairs */
    size_t master_nodes;   /* nodes of the builder's adaptive sampling tree */
    size_t work_bytes;     /* the builder's own peak buffers: O(master_nodes) + per thread */
    /* wall seconds per phase: the per-incidence and scale pre-passes (qinv, qtot), the
     * builder's held-out pairs, the master build, its refinements, the choice of tolerance
     * (pruning + held-out scoring of candidates), packing (with the size-bound rounds), the
     * final scoring of the packed tree; and how many prunes / candidate scorings / master
     * refinements the choice needed */
    double t_pre, t_holdout, t_master, t_refine, t_choose, t_pack, t_score;
    int prunes, scores, refines;
    int src_reciprocal;    /* 1: sampled with one evaluation per sample — opts.src_reciprocal,
                              or a reflection source found reciprocal by itself to rounding
                              (f(i,o) = f(o,i) within 1e-9 on 2048 probe pairs, e.g. a
                              microfacet model): the averaging would change nothing */
    int master_capped;     /* 1: opts.max_master_nodes stopped the sampling tree's refinement */
} gn_ttree_stats;

/* Tabulate component part of src into t (any previous contents freed). For rf: in and out
 * front (z > 0); rb: both back; tf: in front, out back; tb: in back, out front — as the
 * reader queries each part. st may be NULL. */
int gn_ttree_build(gn_ttree *t, gn_part part, const gn_bsdf_src *src, const gn_ttree_opts *o,
                   gn_ttree_stats *st, gn_err *e);

/* gn_ttree_build(t[k], parts[k], src, &o[k], st ? &st[k] : NULL) for k < n (≤ 4), on one
 * thread each when concurrent (src must then be thread-safe, as the builder's own threads
 * need anyway), else one after another; the trees are the same either way. The first
 * failing component's code and message; st may be NULL. (ttree_many.c) */
int gn_ttree_build_parts(int n, gn_ttree *const *t, const gn_part *parts,
                         const gn_bsdf_src *src, const gn_ttree_opts *o, gn_ttree_stats *st,
                         int concurrent, gn_err *e);

/* ------------------------------------------------------------------ Klems */

#define GN_KLEMS_MAXBANDS 16

/* An angle basis: bands of θ (degrees, lower/upper edge) with nphi patches each, patch k
 * of a band centred on φ = k·360/nphi. */
typedef struct gn_klems_basis {
    char name[64];
    int nbands, n;
    double theta_lo[GN_KLEMS_MAXBANDS], theta_hi[GN_KLEMS_MAXBANDS];
    int nphi[GN_KLEMS_MAXBANDS];
} gn_klems_basis;

/* "LBNL/Klems Full" (145), "LBNL/Klems Half" (73), "LBNL/Klems Quarter" (41). */
int gn_klems_basis_named(const char *name, gn_klems_basis *b, gn_err *e);
/* Patch of a direction (z sign ignored: front-exiting convention), its centre, and its
 * projected solid angle Λ = π(cos²θlo − cos²θhi)/nphi. */
int gn_klems_patch(const gn_klems_basis *b, const double v[3]);
void gn_klems_centre(const gn_klems_basis *b, int k, double v[3]);
double gn_klems_lambda(const gn_klems_basis *b, int k);

/* One component as a Klems matrix: m[o·in.n + i] (row = outgoing patch). */
typedef struct gn_klems {
    gn_klems_basis in, out;
    double *m;
} gn_klems;

void gn_klems_free(gn_klems *k);

/* Each patch pair = the mean of src over about nsamples stratified direction pairs in the
 * two patches (nsamples ≤ 0: GN_KLEMS_SAMPLES), component part as for gn_ttree_build:
 * gn_klems_strata's ri² incident × ro² outgoing points. */
#define GN_KLEMS_SAMPLES 1024 /* bsdf2klems's count */
/* The strata per patch side for nsamples pairs: ri = N^¼/(2√2) rounded (1 … 31), ro the
 * nearest to √N/ri at which the ri incident lattice points fall at ri different phases of
 * the outgoing lattice (klems_build.c). 1024 → 2 × 17, 256 → 1 × 16, 4096 → 3 × 22. */
void gn_klems_strata(int nsamples, int *ri, int *ro);
int gn_klems_build(gn_klems *k, gn_part part, const gn_bsdf_src *src, const gn_klems_basis *b,
                   int nsamples, int nthreads, gn_err *e);

/* ------------------------------------------------------------------ LBNL / RADIANCE XML */

typedef enum gn_bxml_kind {
    GN_BXML_KLEMS = 1,
    GN_BXML_TT3 = 3,
    GN_BXML_TT4 = 4,
} gn_bxml_kind;

/* A BSDF XML file: one representation, the components it holds (has[part]), CIE-Y only
 * (colour blocks are read past). Parts are RADIANCE's (front = +z); the XML names are
 * reversed (gn_part_xml_name). */
typedef struct gn_bxml {
    gn_bxml_kind kind;
    int has[4];
    gn_ttree tt[4];
    gn_klems kl[4];
    char name[128], manufacturer[128], device_type[64];
    double thickness_mm; /* 0: not given */
    /* RADIANCE's load-time quantities per part (Lambertian split, dropped components) that
     * gn_bxml_eval uses: set by gn_bxml_read and gn_bxml_prepare; while prepared is 0,
     * gn_bxml_eval recomputes them on every call (O(size of the component)). */
    int prepared;
    struct gn_bxml_prep {
        int loaded, kept; /* component present; not dropped as insignificant */
        double lamb;      /* hemispherical Lambertian value split off (π·min) */
        float sub;        /* the minimum subtracted from every value */
    } prep[4];
} gn_bxml;

void gn_bxml_init(gn_bxml *x, gn_bxml_kind kind);
void gn_bxml_free(gn_bxml *x);

/* Compute x->prep from the components (call again after changing them). */
void gn_bxml_prepare(gn_bxml *x);

/* Read a WindowElement file (libxml2): tensor tree (TensorTree3/4, LBNL/Shirley-Chiu) or
 * Klems (Columns, named or in-file bases), values separated by blanks or commas. Errors
 * name file:line and the element (junk before the XML, a tree with the wrong value count,
 * a missing basis). */
int gn_bxml_read(const char *path, gn_bxml *x, gn_err *e);

/* Write x (one WavelengthData block per component present, none for the others). Klems
 * output validates against the LBNL BSDF XSD 1.7.7. *bytes (may be NULL) gets the size. */
int gn_bxml_write(const gn_bxml *x, const char *path, long long *bytes, gn_err *e);

/* The value RADIANCE's bsdfquery prints for this file and the direction pair (i, o) given
 * to it (file frame, both vectors away from the surface): the component chosen by the
 * sides, RADIANCE's argument order and transmission swap, nearest cell (tree) or patch
 * (Klems), negatives as 0, the Lambertian split and the dropping of insignificant
 * components at load. 0 for a reflection the file does not have; a missing transmission
 * side reads the other one, as RADIANCE does (bxml_eval.c lists the lines mirrored). */
double gn_bxml_eval(const gn_bxml *x, const double i[3], const double o[3]);

#endif
