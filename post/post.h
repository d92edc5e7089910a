/* post.h — the post-capture chain (DESIGN.md §7): normalisation, and the stage runner
 * behind `gonio process` (at the end of this header). Normalisation turns a
 * goniod run's raw detector streams into absolute BSDF streams of the same run, from
 * nothing but what the instrument recorded (darks at every gain range, beam-scan
 * references, the monitor, per-sample gain, integration time and flags).
 *
 * The physics (notes/pgii.md §5, BME's definition):
 *   dark(g, t)  mean of the dark step reads at gain g, linear in time between the two
 *               dark steps that bracket t (nearest outside); never another gain's dark
 *   I_k         integral of beam scan k: ∫∫ (v − dark) cos e da de (a, e in radians,
 *               trapezoid along each row of constant elevation, then across the rows)
 *   P(t)        with a monitor: interp_k(I_k / m_k)(t) · m(t); without: interp_k(I_k)(t)
 *   DSF         (v − dark(t, g)) / P(t);  BSDF = DSF / |cos θo|  (DESIGN.md §3)
 * The detector aperture Ω_det cancels: the scan integral is P_i·R·Ω_det and the scattered
 * signal Ω_det·f·cos θo·P_i·R.
 *
 * Uncertainty (1 σ, stored beside each value in sample.sigma):
 *   σ_v²      = σ_dark(g, t)² + shot·|v − dark| / max(1, integ / 1 ms)
 *   σ_P,rel²  = (σ_I / I)² interpolated + (half the relative difference of the two
 *               bracketing references' I/m)², σ_I propagated from σ_v over the scan points
 *   σ_BSDF    = sqrt(σ_v²/P² + (DSF·σ_P,rel)²) / |cos θo|
 * shot is run.meta "instrument"."shot" (µA² per µA at 1 ms); without it 0 (reported). */
#ifndef GN_POST_H
#define GN_POST_H

#include "base.h"
#include "store.h"
#include "bsdf.h"
#include "fit.h"
#include "interp.h"

#include <stdint.h>

/* Samples flagged like this are kept and marked (flags copied) but left out of fits. */
#define GN_NORM_FLAGGED (GN_SAMPLE_SATURATED | GN_SAMPLE_AFTER_RESUME | GN_SAMPLE_INCOMPLETE)

/* The calibration of one run: dark table, beam integrals, monitor series (opaque). */
typedef struct gn_norm_cal gn_norm_cal;

/* What gn_normalise did. */
typedef struct gn_norm_report {
    int64_t run;
    int streams;             /* normalised streams written */
    int64_t samples;         /* normalised samples written */
    int64_t flagged;         /* of those, with a GN_NORM_FLAGGED bit */
    int64_t skipped_grazing; /* raw samples with |cos θo| < 1e-9 (no BSDF defined) */
    int references;          /* beam scans found */
    int darks;               /* dark steps found (all gain ranges) */
    int dark_gains;          /* gain ranges with a dark */
    int monitor;             /* 1: P followed the monitor between references */
    int shot_known;          /* 0: run.meta has no "instrument"."shot" (shot noise taken 0) */
    double shot;
    int replaced;                /* earlier normalised streams removed */
    double p_min_rel, p_max_rel; /* min and max of P over the samples, relative to its mean */
    double seconds;              /* wall time */
} gn_norm_report;

/* Normalise run `run` of an open read-write store in one transaction: its earlier
 * normalised streams (source 'normalise') are replaced, one BSDF stream is written per raw
 * primary stream, run.meta gets "normalise": {...}. Raw streams are never changed. A run
 * without darks, references, or a dark at a gain some sample needs is refused with a
 * message naming the run and what is missing; nothing is written then. */
int gn_normalise(gn_store *s, int64_t run, gn_norm_report *rep, gn_err *e);

/* The same on a database path (opened read-write, index built). */
int gn_normalise_path(const char *db, int64_t run, gn_norm_report *rep, gn_err *e);

/* Load the calibration of a run (dark, reference and monitor streams, run.meta). */
int gn_norm_cal_load(gn_store *s, int64_t run, gn_norm_cal **out, gn_err *e);
void gn_norm_cal_free(gn_norm_cal *c);

/* Figures of a loaded calibration, for reports. */
void gn_norm_cal_describe(const gn_norm_cal *c, gn_norm_report *rep);

/* Normalise n raw samples in place (v[0] → BSDF, sigma set, flags kept); samples with
 * |cos θo| < 1e-9 get v[0] = NAN. Samples whose gain has no dark get v[0] = NAN and are
 * counted in *missing (the gain of the first one in *missing_gain). P of each sample is
 * written to p_out when it is not NULL. Returns 0, or an error when a monitor value is
 * needed and none exists. Pure computation on the loaded tables: the throughput core. */
int gn_norm_cal_apply(const gn_norm_cal *c, gn_sample *x, size_t n, double *p_out, int64_t *missing,
                      int *missing_gain, gn_err *e);

/* ------------------------------------------------------------ content hashes (hash.c) */

/* 64-bit FNV-1a over a canonical byte stream (gn_hash_u64/f64: 8 little-endian bytes;
 * gn_hash_str: length-prefixed, NULL distinct from ""). */
typedef struct gn_hash {
    uint64_t h;
} gn_hash;
void gn_hash_init(gn_hash *h);
void gn_hash_bytes(gn_hash *h, const void *p, size_t n);
void gn_hash_u64(gn_hash *h, uint64_t v);
void gn_hash_f64(gn_hash *h, double v);
void gn_hash_str(gn_hash *h, const char *s);
void gn_hash_hex(uint64_t v, char out[17]); /* 16 lowercase hex digits */

/* ------------------------------------------------------------ the stage runner (process.c) */

/* `gonio process`: the post stages of a run in order (normalise, Walter fit, exports, and
 * later stages as they land — each one entry of the stage table in process.c: name, input
 * hash, run). Every stage that runs stores its results as artifact rows of the run, all
 * rows of one stage in one transaction, each with metrics {"input_hash", figures...},
 * wall_s and peak_rss_kb. A stage whose input hash equals that of its latest artifacts,
 * and whose files still exist where this invocation would write them, is not run again
 * ("unchanged"); force reruns everything. */

#define GN_PROCESS_MAX_STAGES 8

/* Export targets as bits: 1u << gn_export_target. */
#define GN_PROCESS_EXPORT_ALL 0xFu

typedef enum gn_stage_status {
    GN_STAGE_RAN = 0,
    GN_STAGE_UNCHANGED = 1, /* same input hash, outputs intact: not run */
    GN_STAGE_NOT_NEEDED = 2 /* the run does not need it (e.g. imported, already normalised) */
} gn_stage_status;

const char *gn_stage_status_name(gn_stage_status s); /* "ran", "unchanged", "not needed" */

/* Progress of the runner: event 0 a stage starts, 1 it ended (status, seconds), 2 a
 * fraction of a running stage (frac; sub names the step, may be NULL). */
typedef void (*gn_process_progress_fn)(void *ctx, int event, const char *stage, const char *sub,
                                       double frac, gn_stage_status status, double seconds);

typedef struct gn_process_opts {
    const char *out_dir; /* where files go (fit.json, export/); created if missing */
    unsigned exports;    /* export targets (bits); 0: GN_PROCESS_EXPORT_ALL */
    int force;           /* 1: run every stage */
    const struct gn_scene *scene; /* NULL: every stage and every export (exports above); else only
                              what the scene needs (see gn_process) */
    double tree_budget;    /* without a scene: the trees' error budget (ttree stage and the
                              RADIANCE export; 0: 0.05) */
    size_t tree_max_bytes; /* without a scene: the RADIANCE export tree's cap per component
                              (0: 440000) */
    gn_process_progress_fn progress;
    void *progress_ctx;
} gn_process_opts;

/* What one stage did (or what its stored artifacts say, when unchanged). */
typedef struct gn_stage_report {
    const char *name;
    gn_stage_status status;
    char input_hash[17];
    char note[160];       /* not needed: why */
    char figure[200];     /* the stage's key figure, one line */
    double wall_s;        /* of the run that made the artifacts */
    long peak_rss_kb;
    int64_t first_artifact, last_artifact; /* ids of its artifact rows (0: none) */
    int nartifacts;
    char *metrics;        /* JSON array of its rows' metrics objects (malloc'd; may be NULL) */
} gn_stage_report;

typedef struct gn_process_report {
    int64_t run;
    char out_dir[4096]; /* absolute */
    int nstages;
    gn_stage_report stage[GN_PROCESS_MAX_STAGES];
    int64_t artifacts_added;
    int64_t artifacts_removed; /* with a scene: rows (and their files) it no longer needs */
    char *fit_json; /* the fit artifact's content (malloc'd; NULL when no fit) */
} gn_process_report;

/* With a scene (opts.scene) the run is first checked against it (gn_scene_check: a
 * component it did not measure fails before any work and writes nothing); the exports are
 * the scene's renderers; the interp and ttree stages run only for a renderer that takes
 * the tensor-tree XML (radiance), the tree holding only the scene's components, sized for
 * its error_budget; a stage's input hash covers the scene fields it reads. After the
 * chain, the run's artifact rows of these stages other than the latest execution of each
 * stage that ran or was unchanged are removed, with the files they name inside the output
 * directory that no kept row names: what is kept is what the scene needs.
 * Run the post stages of run `run` of the session database db (opened read-write).
 * GN_ENOTFOUND for no such run, or a run that is neither a goniod capture nor has
 * normalised streams; a failing stage stops the chain with its error (what ran before it
 * stays stored). Release the report with gn_process_report_free. */
int gn_process(const char *db, int64_t run, const gn_process_opts *o, gn_process_report *r,
               gn_err *e);
void gn_process_report_free(gn_process_report *r);

/* ------------------------------------------------------------ the scene spec (scene.c) */

/* What a scene uses of a material (SCENE.json, read strictly):
 *   {"name": "...", "comment": "...",                      optional strings
 *    "components": ["r_front", "t_front"],                any of r_front, r_back, t_front, t_back
 *    "colour": "Y",                                       "Y" or "XYZ"
 *    "error_budget": 0.1,                                 held-out relative RMS, in (0, 1]
 *    "renderers": ["radiance", "gltf"],                   any of radiance, mitsuba, pbrt, gltf
 *    "max_tree_bytes": 440000}                            optional: RADIANCE tree cap
 * Lists are non-empty with no name twice. r_front is reflection with light on the front
 * side (gn_part GN_PART_RF), t_back transmission with light on the back (GN_PART_TB). */
typedef enum gn_scene_colour { GN_SCENE_Y = 0, GN_SCENE_XYZ = 1 } gn_scene_colour;

typedef struct gn_scene {
    char file[256]; /* as given, for messages */
    char name[128];
    char comment[512];
    unsigned components;    /* bit gn_part set for each component */
    int component_index[4]; /* position of each gn_part in $.components (−1: absent) */
    gn_scene_colour colour;
    double error_budget;
    unsigned renderers; /* bit gn_export_target set for each renderer */
    size_t max_tree_bytes; /* "max_tree_bytes" (optional integer, 10000 … 1e9): the RADIANCE
                              export's tree cap per component; 0: not given (440000) */
} gn_scene;

/* Parse a scene spec held in text (file names it in messages: "file: $.path: what"). */
int gn_scene_parse(const char *file, const char *text, size_t len, gn_scene *s, gn_err *e);
/* Read and parse the file at path. */
int gn_scene_load(const char *path, gn_scene *s, gn_err *e);
/* "r_front", "r_back", "t_front", "t_back". */
const char *gn_scene_component_name(gn_part p);
/* Set in gn_scene_check's measured when some primary stream of the run has 3 channels. */
#define GN_SCENE_MEASURED_3CH (1u << 8)
/* Whether run `run`, which measured the components `measured` (bits gn_part, plus
 * GN_SCENE_MEASURED_3CH), can serve the scene: XYZ is refused naming $.colour and what
 * the run measured ("window.json: $.colour: XYZ: run 3 measured luminance (Y) only"), else
 * an error naming the first component it lacks ("window.json: $.components[1]: t_front:
 * run 3 measured no transmission"). */
int gn_scene_check(const gn_scene *s, unsigned measured, int64_t run, gn_err *e);

/* ------------------------------------------------------------ representations (repr.c) */

/* Any stored BSDF behind one handle, told by content: a Walter fit (JSON), a WKB14
 * interpolant (interp.h binary) or an LBNL/RADIANCE XML file (tree or Klems). */
typedef enum gn_repr_kind { GN_REPR_FIT = 1, GN_REPR_INTERP = 2, GN_REPR_XML = 3 } gn_repr_kind;

typedef struct gn_repr {
    gn_repr_kind kind;
    gn_walter m;    /* FIT */
    gn_interp *ip;  /* INTERP */
    gn_bxml *x;     /* XML (malloc'd) */
    unsigned parts; /* bit gn_part set for each component it holds */
    int isotropic;
    double rot_deg; /* of the view gn_repr_src lends (FIT, XML) */
    char path[4096];
} gn_repr;

int gn_repr_open(const char *path, gn_repr *r, gn_err *e);
void gn_repr_close(gn_repr *r);
const char *gn_repr_kind_name(gn_repr_kind k);

/* f(i, o) in the pab-opto frame (an XML file's frame is RADIANCE's: pab-opto φ + 90°). */
double gn_repr_eval(const gn_repr *r, const double i[3], const double o[3]);

/* r as a source whose vectors are Rz(rot_deg)·v_pab (rot 90: RADIANCE's XML frame). One view
 * per handle at a time (FIT and XML keep rot_deg in r). */
void gn_repr_src(gn_repr *r, double rot_deg, gn_bsdf_src *src);

/* ------------------------------------------------------------ error figures (heldout.c) */

/* Exact held-out values: lines "θi φi θo φo bsdf" (pab-opto degrees), '#' comments. */
typedef struct gn_truth {
    size_t n, cap;
    double *v; /* 5 per value */
} gn_truth;
int gn_truth_load(const char *path, gn_truth *t, gn_err *e);
void gn_truth_free(gn_truth *t);

/* rel_rms = √(Σ(f̂−f)²/Σf²), log_rms = RMS ln((f̂⁺+1e-3)/(f⁺+1e-3)) over n points. */
typedef struct gn_herr {
    size_t n;
    double rel_rms, log_rms;
} gn_herr;

/* Forward f̂(i, o) and reversed f̂(o, i) (the renderer's order) against f(i, o), and the
 * largest relative gap |f̂(i,o) − f̂(o,i)|/max over the points (values > 1e-6). */
typedef struct gn_herr2 {
    gn_herr fwd, rev;
    double recip_gap;   /* largest |f(i,o) − f(o,i)| / max of the two over the pairs below */
    size_t recip_pairs; /* pairs evaluated in both orders: all of them, or for a source with
                         * recip_refl every 16th reflection pair (the rest take the forward
                         * value, after every one of these probes was found bitwise equal) */
} gn_herr2;

/* Errors of src (pab-opto frame) at the truth points of one hemisphere ('r', 't', or 0 for
 * all); reverse 0: rev = fwd and no gap. Scored on all cores in fixed chunks summed in
 * order (the same figures for any thread count), so src->eval must be thread-safe. */
void gn_truth_errors(const gn_truth *t, const gn_bsdf_src *src, int hemisphere, int reverse,
                     gn_herr2 *out);

/* The same against the samples of d (held 1: held-out only, 0: training, −1: all); noisy
 * values, negatives included. */
void gn_data_errors(const gn_fit_data *d, int held, const gn_bsdf_src *src, int hemisphere,
                    int reverse, gn_herr2 *out);

/* The error figures of src per side it holds (parts), as a jansson object (json_t *, the
 * caller's reference): {"reflection": {"held_out_samples": {...}, "truth": {...}},
 * "transmission": ...}, each {"n", "rel_rms", "log_rms"} plus, in both argument orders
 * (reflection always, transmission when reverse_t), "rel_rms_reversed",
 * "log_rms_reversed", "reciprocity_gap". d (its held-out samples) or truth may be NULL. */
void *gn_errors_json(const gn_bsdf_src *src, unsigned parts, const gn_fit_data *d,
                     const gn_truth *truth, int reverse_t);

/* Directional albedo of src for light from i by an n × n midpoint rule over the
 * Shirley–Chiu square (equal projected solid angle; n ≤ 0: 512): R on i's side, T the other. */
void gn_src_albedo(const gn_bsdf_src *src, const double i[3], int n, double *R, double *T);
/* gn_src_albedo(srcs[k], dirs[k], quad, R + k, T + k) for k < n, the jobs shared by
 * nthreads threads (≤ 0: 2; albedo_many.c); each source's eval and slices must be
 * thread-safe. The values are those of the single calls. */
void gn_src_albedo_many(int n, const gn_bsdf_src *const *srcs, const double (*dirs)[3], int quad,
                        int nthreads, double *R, double *T);

/* ------------------------------------------------------------ a slice cache (srccache.c) */

/* An isotropic source (f depends on θi, θo, φo − φi only) tabulated as its slices at incident
 * θ = 0, step, 2·step, … 90° on the sides asked (bit 0 front, bit 1 back), then evaluated by
 * a linear blend of the two slices bracketing θi with o rotated into their azimuth: exact
 * at the nodes, two slice evaluations per pair (table_res > 0: each node tabulated on
 * table_res² Shirley–Chiu cell centres per out hemisphere, equal-area layout, and read
 * bilinearly). For the tree and Klems builders on the
 * interpolant, whose own evaluation is a displacement interpolation per pair. src must
 * outlive the cache; its slice_eval must be read-only. */
typedef struct gn_src_cache gn_src_cache;
int gn_src_cache_new(const gn_bsdf_src *src, double step_deg, int table_res, unsigned sides,
                     int nthreads, gn_src_cache **out, gn_err *e);
void gn_src_cache_free(gn_src_cache *c);
/* The cache as a source (thread-safe; valid while c lives). */
void gn_src_cache_src(gn_src_cache *c, gn_bsdf_src *out);

/* ------------------------------------------- an anisotropic slice cache (srccache2.c) */

/* Any source (no symmetry assumed) tabulated as forward slices at the (nodes + 1)² corners
 * of a nodes × nodes grid on each asked side's Shirley–Chiu square (bit 0 front, bit 1
 * back), each on table_res² cell centres per out hemisphere (gn_interp_src_table for the
 * interpolant, slice_eval otherwise), built on nthreads threads (≤ 0: 2). A value blends
 * the four nodes around i bilinearly, each table read at o rotated by the rotation that
 * takes i's specular direction to the node's (mirror in reflection, −i in transmission;
 * flags GN_SC2_PLAIN: at o itself); reflection is made reciprocal with the source's
 * confidence weights as gn_src_cache does (bitwise in both orders), transmission is
 * forward only. Exact at the nodes to table resolution. Memory: (nodes + 1)² · 8·table_res²
 * bytes per side. src must outlive the cache; its slice_eval must be read-only. */
#define GN_SC2_PLAIN 1u
typedef struct gn_src_cache2 gn_src_cache2;
int gn_src_cache2_new(const gn_bsdf_src *src, int nodes, int table_res, unsigned sides,
                      unsigned flags, int nthreads, gn_src_cache2 **out, gn_err *e);
void gn_src_cache2_free(gn_src_cache2 *c);
/* Bytes held by the cache's tables and node lists. */
size_t gn_src_cache2_bytes(const gn_src_cache2 *c);
/* The cache as a source (thread-safe; valid while c lives). */
void gn_src_cache2_src(gn_src_cache2 *c, gn_bsdf_src *out);

#endif
