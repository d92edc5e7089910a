/* fit.h — the fit module's one public header: measured samples in (Mountain files or a
 * session run), solid-angle weights, grazing cut-off and held-out split; the Walter 2007
 * fit in its well-posed form (notes/walter-fit.md §4: nonlinear θ = (αr, αt, η) bounded,
 * linear c = (kd, ksr·f0r, ksr·(1−f0r), kst·(1−f0t) [, kdt]) ≥ 0 projected out by an
 * exact NNLS, grid + multistart + log polish), its diagnostics and error figures, the
 * naive 9-parameter fit kept as the reference it improves on, and the fit's JSON form.
 * The renderer exports of a fit live in export/ (export.h).
 *
 * Everything here is C11 and double precision; the only C++ is the Ceres bridge behind
 * fit/lsq.h (private). Directions follow bsdf.h: unit vectors pointing away from the
 * surface, +z the front normal, pab-opto angles in degrees. */
#ifndef GN_FIT_H
#define GN_FIT_H

#include "base.h"
#include "bsdf.h"

#include <stddef.h>
#include <stdint.h>

/* ------------------------------------------------------------------ data */

/* One measured sample. */
typedef struct gn_fit_sample {
    double i[3], o[3]; /* unit directions (towards the light, towards the detector) */
    double y;          /* BSDF value, sr⁻¹ (zeros and negatives kept: the noise floor) */
    double w;          /* solid-angle weight, sr (1 until gn_fit_data_weights) */
    int32_t group;     /* index into gn_fit_data.groups */
    int32_t nn;        /* nearest neighbour in the same group (-1: none), from the weights */
    uint8_t held;      /* 1: held out of the fit, used for the error figures only */
} gn_fit_sample;

/* One incident direction and hemisphere ('r' reflection, 't' transmission). */
typedef struct gn_fit_group {
    double theta_i, phi_i;
    int hemisphere;
    size_t n;
} gn_fit_group;

typedef struct gn_fit_data {
    gn_fit_sample *s;
    size_t n, cap;
    gn_fit_group *groups;
    size_t ngroups, gcap;
    size_t dropped_nonfinite; /* NaN/Inf values or angles */
    size_t dropped_side;      /* output on the wrong side for the group's hemisphere, or θo = 90 */
    size_t dropped_grazing;   /* removed by gn_fit_data_cut_grazing */
    size_t negatives;         /* kept samples with y < 0 */
    size_t dropped_flagged;   /* store samples skipped for their flags (saturated, ...) */
} gn_fit_data;

void gn_fit_data_init(gn_fit_data *d);
void gn_fit_data_free(gn_fit_data *d);

/* Index of the group (θi, φi, hemisphere 'r'/'t'), created if new. */
int gn_fit_data_group(gn_fit_data *d, double theta_i, double phi_i, int hemisphere, int *gid,
                      gn_err *e);

/* Quantity of an added value. DSF = BSDF·|cos θo| is divided back. */
typedef enum gn_fit_quantity { GN_FIT_BSDF = 0, GN_FIT_DSF = 1 } gn_fit_quantity;

/* Add one sample (pab-opto degrees) to group gid. Non-finite values or angles are counted
 * in dropped_nonfinite, an output direction on the wrong side (or in the surface plane) in
 * dropped_side; neither is an error. Returns 0 or GN_ENOMEM/GN_EINVAL. */
int gn_fit_data_add(gn_fit_data *d, int gid, double theta_o, double phi_o, double value,
                    gn_fit_quantity q, gn_err *e);

/* Append the samples of one pab-opto Mountain file (normalised quantities only; raw
 * detector files are refused with GN_EFORMAT). */
int gn_fit_data_load_pab(gn_fit_data *d, const char *path, gn_err *e);

/* Append the samples of nfiles Mountain files as gn_fit_data_load_pab on each in turn
 * would (groups, samples and counters bitwise the same), the files parsed on nthreads
 * threads (≤ 0: online CPUs, at most 8). With weighted non-NULL and k > 0, each file's
 * group is weighed on its thread as gn_fit_data_weights(d, k) would weigh it; *weighted
 * is then 1 if that covers d (d was empty and no two files share a group: the values are
 * bitwise gn_fit_data_weights'), else 0 with the weights reset (call it yourself). On an
 * error the first failing file in argument order is named (path:line: ...), d holds the
 * files before it, and every buffer of the later files is freed. */
int gn_fit_data_load_pab_files(gn_fit_data *d, const char *const *files, int nfiles,
                               int nthreads, int k, int *weighted, gn_err *e);

/* Append the normalised primary streams of a run from a session database (opened
 * read-only). GN_ENOTFOUND for a missing run or a run without normalised streams.
 * Samples with a flag bit in GN_FIT_SKIP_FLAGS are left out and counted in
 * dropped_flagged; the _flags form takes the mask (0: keep every sample). */
int gn_fit_data_load_store(gn_fit_data *d, const char *db_path, int64_t run, gn_err *e);
int gn_fit_data_load_store_flags(gn_fit_data *d, const char *db_path, int64_t run,
                                 unsigned skip_flags, gn_err *e);

/* The store's sample flags (store.h GN_SAMPLE_*) a fit leaves out by default: saturated
 * (1), first after a resume (2), of an incomplete step (8). Remeasured (4) is kept. */
#define GN_FIT_SKIP_FLAGS (1u | 2u | 8u)

/* Solid-angle weights: per group, the area of the spherical cap through the k-th nearest
 * neighbour (k-d tree) divided by k, capped at 4× the group's median weight (isolated
 * points at a coverage edge must not dominate); also sets gn_fit_sample.nn. k ≤ 0: 8.
 * Groups with fewer than k + 1 samples get 2π/n each. */
int gn_fit_data_weights(gn_fit_data *d, int k, gn_err *e);
/* The same on nthreads threads (≤ 0: online CPUs, at most 8; groups in parallel): the
 * values are bitwise those of one thread. gn_fit_data_weights uses ≤ 0. */
int gn_fit_data_weights_threads(gn_fit_data *d, int k, int nthreads, gn_err *e);

/* Remove samples whose θi or θo (measured from the normal on its own side) exceeds
 * theta_max_deg; counted in dropped_grazing. theta_max_deg ≥ 90 does nothing. */
void gn_fit_data_cut_grazing(gn_fit_data *d, double theta_max_deg);

/* Mark a deterministic pseudo-random fraction (0 ≤ fraction < 1) of the samples as held
 * out (hash of the index and seed). Returns the number held out. */
size_t gn_fit_data_hold_out(gn_fit_data *d, double fraction, uint64_t seed);

/* Synthetic data from a model (tests, benchmarks): for every incident θ in theta_i (φi = 0,
 * or the listed phi_i), reflection and (if the model transmits) transmission groups with
 * n_dir Fibonacci directions per hemisphere up to theta_o_max, plus n_zoom directions
 * within zoom_deg of each specular peak (uniform in radius: denser at the centre); none
 * within blind_deg of the incident direction. Noise y = f·(1 + rel·N) + abs·N; then a
 * fraction frac_bad of the values is replaced by NaN (half) or −|noise| (half). */
typedef struct gn_fit_synth_spec {
    const double *theta_i, *phi_i; /* phi_i may be NULL */
    int n_inc;
    int n_dir, n_zoom;
    double zoom_deg, blind_deg, theta_o_max;
    double noise_rel, noise_abs, frac_bad;
    uint64_t seed;
} gn_fit_synth_spec;
int gn_fit_synth(gn_fit_data *d, const gn_walter *m, const gn_fit_synth_spec *spec, gn_err *e);

/* ------------------------------------------------------------------ the fit */

typedef enum gn_fit_variant {
    GN_FIT_PHYSICAL = 0, /* bsdf GN_TLOBE_WALTER (model "walter") */
    GN_FIT_CAL = 1,      /* GN_TLOBE_CAL, the RADIANCE WalterBSDF.cal convention ("walter-cal") */
    GN_FIT_THIN = 2,     /* GN_TLOBE_THIN, thin-walled sheet ("thin") */
    GN_FIT_AUTO = 3,     /* fit the three, keep the lowest held-out log-RMS */
} gn_fit_variant;

/* "physical", "cal", "thin", "auto". */
int gn_fit_variant_from_name(const char *name, gn_fit_variant *v, gn_err *e);
const char *gn_fit_variant_name(gn_fit_variant v);

/* The metric of the projected (VarPro) stage; w is the solid-angle weight, c = |cos θi|:
 *   COSL2  r = √w·c·(f − y)                        (Ngan et al. 2005)
 *   LOG    r = √w·(ln(1 + c·f) − ln(1 + c·max(y,0))), projected with its first-order
 *          weights √w·c/(1 + c·y*), y* = max(y, y of the nearest neighbour) (a corrupted
 *          value inside a peak keeps the peak's weight)
 *   REL    r = √w·(f − y)/max(y, δ), δ = 0.1 × the median positive y */
typedef enum gn_fit_metric { GN_FIT_COSL2 = 0, GN_FIT_LOG = 1, GN_FIT_REL = 2 } gn_fit_metric;
int gn_fit_metric_from_name(const char *name, gn_fit_metric *m, gn_err *e);
const char *gn_fit_metric_name(gn_fit_metric m);

/* Progress: stage name and a fraction in [0,1]. */
typedef void (*gn_fit_progress_fn)(void *ctx, const char *stage, double frac);

typedef struct gn_fit_opts {
    gn_fit_variant variant;
    gn_fit_metric metric; /* of the projected stage (default LOG: COSL2 is peak-dominated and
                             loses narrow transmission lobes, notes §8) */
    int nstarts;          /* distinct grid starts, ≥ 4 (default 4) */
    int polish;           /* 1 (default): log-metric polish of all identifiable parameters */
    double robust_scale;  /* > 0: Cauchy loss of this scale (log units) in the polish; 0 none */
    int kdt;              /* -1 (default): fit kdt where there is transmission data; 0/1 */
    double f0r_fixed;     /* f0r when the data cannot determine it (default 0.04) */
    double alpha_min, alpha_max; /* default 1e-4, 1 */
    double eta_min, eta_max;     /* default 1 + 1e-3, 3 */
    double resolution_deg;       /* instrument angular resolution (default 0.0573 = 1 mrad) */
    size_t subsample;     /* samples for grid and multistart (default 40000; 0: all) */
    int max_iter;         /* per Ceres solve (default 100) */
    int nthreads;         /* default: online CPUs, at most 8 */
    gn_fit_progress_fn progress;
    void *progress_ctx;
    int include_flagged;  /* 1: load flagged store samples too (default 0: GN_FIT_SKIP_FLAGS) */
} gn_fit_opts;

void gn_fit_opts_default(gn_fit_opts *o);

/* Identifiable parameters, in this order (absent ones have active == 0):
 * αr, αt, η (nonlinear), then kd, a = ksr·f0r, b = ksr·(1−f0r) (or ksr alone when f0r is
 * fixed), t = kst·(1−f0t), kdt (linear, ≥ 0). */
enum {
    GN_FP_ALPHA_R = 0,
    GN_FP_ALPHA_T,
    GN_FP_ETA,
    GN_FP_KD,
    GN_FP_A,
    GN_FP_B,
    GN_FP_T,
    GN_FP_KDT,
    GN_FP_N
};
const char *gn_fit_param_name(int k); /* "alpha_r", ..., "kdt" */

/* Diagnostic flags (bits of gn_fit_result.flags). */
enum {
    GN_FLAG_AT_BOUND = 1u << 0,        /* a nonlinear parameter ended at a bound */
    GN_FLAG_F0R_UNDETERMINED = 1u << 1,/* no grazing reflection data (θd > 60°): f0r fixed */
    GN_FLAG_ANISOTROPY = 1u << 2,      /* cos 2φh / sin 2φh structure in the peak residuals */
    GN_FLAG_BELOW_RESOLUTION = 1u << 3,/* lobe half-width below the angular resolution */
    GN_FLAG_RESIDUAL_STRUCTURE = 1u << 4, /* neighbouring residuals correlated: misfit */
    GN_FLAG_RANK_DEFICIENT = 1u << 5,  /* final Jacobian (near) singular: no standard errors */
    GN_FLAG_SMALL_ALPHA = 1u << 6,     /* α < 1e-3: pbrt treats it as specular */
    GN_FLAG_F0R_AT_BOUND = 1u << 7,    /* f0r = 0 or 1 */
};
const char *gn_fit_flag_name(unsigned bit); /* "at_bound", ... */

/* One start of the multistart stage. */
typedef struct gn_fit_start {
    double theta0[3]; /* grid point (αr, αt, η) */
    double theta[3];  /* after the bounded trust-region solve */
    double cost;      /* ½Σr² on the stage's samples */
    int iterations;
    int converged;
} gn_fit_start;

/* Hemispherical energy of one group: Σ w·y·|cos θo| (measured), the same sum of the
 * model at the samples, and the model's directional albedo by quadrature. */
typedef struct gn_fit_energy {
    double theta_i, phi_i;
    int hemisphere;
    double measured, model_at_samples, model;
} gn_fit_energy;

/* Error figures on a sample set: rel_rms = √(Σw c²(f−y)²/Σw c²y²) (cos-weighted relative),
 * log_rms = √(Σw (ln(1+c y⁺) − ln(1+c f))²/Σw), c = |cos θi|. */
typedef struct gn_fit_errors {
    size_t n;
    double rel_rms, log_rms;
} gn_fit_errors;

#define GN_FIT_MAX_STARTS 16
#define GN_FIT_MAX_NOTES 16

typedef struct gn_fit_result {
    gn_fit_variant variant;     /* the fitted variant (after AUTO) */
    gn_walter model;            /* ready to evaluate */
    gn_walter_params params;    /* the paper's parameters (ηi = 1, f0t by the stated rule) */
    double p[GN_FP_N];          /* identifiable parameters */
    double se[GN_FP_N];         /* standard errors (NAN where unavailable) */
    int active[GN_FP_N];
    double lo[3], hi[3];        /* bounds of αr, αt, η */
    double corr_alphat_eta;     /* NAN when not fitted */
    double rcond;               /* reciprocal condition of the scaled JᵀJ of the final fit */
    int f0r_fixed;              /* 1: f0r fixed to opts.f0r_fixed */
    unsigned flags;
    char notes[GN_FIT_MAX_NOTES][160]; /* one line per flag, with the numbers */
    int nnotes;
    gn_fit_start starts[GN_FIT_MAX_STARTS];
    int nstarts;
    double anisotropy;          /* amplitude of the cos 2φh fit of the log residuals */
    double residual_corr;       /* neighbour correlation of the log residuals */
    double halfwidth_r_deg, halfwidth_t_deg, resolution_deg;
    gn_fit_errors train, held;  /* held.n == 0: nothing held out */
    gn_fit_energy *energy;      /* one per group (malloc'd) */
    size_t nenergy;
    double variant_log_rms[3];  /* AUTO: held-out log-RMS of physical, cal, thin (else NAN) */
    size_t n_train, n_fit_stage; /* samples fitted; samples in the grid/multistart stage */
    double seconds_grid, seconds_starts, seconds_refine, seconds_polish, seconds;
    int iter_refine, iter_polish; /* trust-region iterations of those stages */
    long peak_rss_kb;
    gn_fit_metric metric;
} gn_fit_result;

/* Fit the Walter model to d (weights set, held-out samples marked) with o (NULL: defaults).
 * Returns 0 (the flags say how much to trust it) or GN_EINVAL (no data, no reflection
 * data, bad options) / GN_ENOMEM. *r must be released with gn_fit_result_free. */
int gn_fit_walter(const gn_fit_data *d, const gn_fit_opts *o, gn_fit_result *r, gn_err *e);

void gn_fit_result_free(gn_fit_result *r);

/* Error figures of model m on the held-out (held = 1), training (held = 0) or all
 * (held = -1) samples of d. */
gn_fit_errors gn_fit_errors_of(const gn_fit_data *d, const gn_walter *m, int held);

/* ------------------------------------------------------------------ the naive fit */

/* The paper's literal 9-parameter problem (kd, ksr, f0r, αr, kst, f0t, αt, ηi, ηo) in the
 * COSL2 metric, one bounded trust-region solve from *p (physical lobe). Kept as the
 * reference: it converges to the same curve with ηi, ηo, f0t anywhere along the
 * invariances. On return *p holds the solution. */
typedef struct gn_fit_naive_result {
    double cost;
    int iterations, converged;
    double seconds;
    double rcond; /* reciprocal condition of the scaled JᵀJ at the solution */
} gn_fit_naive_result;
int gn_fit_naive(const gn_fit_data *d, gn_walter_params *p, int max_iter, int nthreads,
                 gn_fit_naive_result *r, gn_err *e);

/* Reciprocal condition (smallest / largest eigenvalue of the column-scaled JᵀJ) of the
 * COSL2 least-squares problem at p on the training samples of d: the 9-parameter naive
 * one (naive = 1) or the reduced identifiable one (naive = 0). */
double gn_fit_rcond_at(const gn_fit_data *d, const gn_walter_params *p, int naive);

/* ------------------------------------------------------------------ the fit as JSON */

/* Write the fit (parameters under the paper's keys, identifiable set, standard errors,
 * starts, flags, errors, energy, timings) as a JSON object to path ("-": stdout), or
 * return it as malloc'd text (gn_fit_json_text). data may be NULL (no data counts). */
int gn_fit_json_write(const gn_fit_result *r, const gn_fit_data *d, const char *path, gn_err *e);
char *gn_fit_json_text(const gn_fit_result *r, const gn_fit_data *d);

/* Read a fit written by gn_fit_json_write back into an evaluable model. */
int gn_fit_json_load(const char *path, gn_walter *m, gn_walter_params *p, gn_err *e);

#endif
