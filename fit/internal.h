/* internal.h — private to fit/ (not included by fit.h): the pieces the fit's stages share:
 * a parallel loop, the k-d tree, the exact small NNLS, the problem design (which columns
 * and nonlinear parameters a variant fits on which data), the projected (VarPro) cost,
 * the full-parameter residuals of the polish, the small dense linear algebra of the
 * covariance, and timing/memory helpers. */
#ifndef GN_FIT_INTERNAL_H
#define GN_FIT_INTERNAL_H

#include "fit.h"
#include "lsq.h"

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ------------------------------------------------------------------ par.c */

/* Call fn(ctx, t, begin, end) over [0, n) in parallel: thread t (0 ≤ t < nthreads) gets
 * several interleaved chunks, one call each, so fn must ACCUMULATE into per-thread slot t
 * (nthreads ≤ 1 or small n: one call in the caller's thread, t = 0). */
typedef void (*gn_par_fn)(void *ctx, int t, size_t begin, size_t end);
void gn_par_for(int nthreads, size_t n, gn_par_fn fn, void *ctx);

/* Online CPUs, clamped to [1, 8]. */
int gn_par_cpus(void);

/* ------------------------------------------------------------------ kdtree.c */

/* A static 3-d tree over n points (row-major xyz), built once, queried for k nearest. */
typedef struct gn_kdtree gn_kdtree;
int gn_kdtree_build(gn_kdtree **out, const double *pts, size_t n);
void gn_kdtree_free(gn_kdtree *t);

/* The k (≤ 32) nearest points to q other than index self (−1: none excluded), by
 * Euclidean distance: idx[] and squared distances d2[] in ascending order. Returns the
 * number found (< k when the tree is small). */
int gn_kdtree_knn(const gn_kdtree *t, const double q[3], long self, int k, size_t *idx,
                  double *d2);

/* gn_kdtree_knn for the tree's own point at storage position pos (gn_kdtree_order()[pos]),
 * itself excluded: the same neighbours and distances, found faster (the storage
 * neighbours bound the search from the start). */
int gn_kdtree_knn_at(const gn_kdtree *t, size_t pos, int k, size_t *idx, double *d2);

/* The point indices in the tree's storage order (n of them): queries made in this order
 * read the tree's memory in runs. */
const size_t *gn_kdtree_order(const gn_kdtree *t);

/* ------------------------------------------------------------------ nnls.c */

#define GN_NNLS_MAX 6

/* Exact solution of min ½cᵀGc − bᵀc subject to c ≥ 0 for m ≤ GN_NNLS_MAX columns by
 * enumerating the supports (Jacobi-scaled; a column with G_jj = 0 is held at 0, a support
 * whose Gram is not positive definite is skipped). Returns the objective value at c. */
double gn_nnls(int m, const double *G, const double *b, double *c);

/* ------------------------------------------------------------------ design.c */

/* The problem a variant poses on a data set: the fitted columns as combinations of the
 * basis columns (f0r fixed merges RA and RB), and the nonlinear parameters fitted. */
typedef struct gn_design {
    gn_fit_variant variant;
    gn_tlobe tlobe;
    int has_r, has_t;           /* data has reflection / transmission samples */
    int f0r_fixed;
    double f0r;                 /* when fixed */
    int ncol;                   /* fitted linear columns */
    int col_fp[GN_NNLS_MAX];    /* their GN_FP_* index */
    double map[GN_NNLS_MAX][GN_WALTER_NCOL]; /* fitted column j = Σ_k map[j][k]·basis_k */
    int nth;                    /* nonlinear parameters fitted */
    int th_fp[3];               /* their GN_FP_* index */
    double lo[3], hi[3];        /* bounds, by GN_FP_ALPHA_R..GN_FP_ETA */
    double theta_fixed[3];      /* values of the unfitted nonlinear parameters */
} gn_design;

/* Build the design for variant v on data d with options o. */
void gn_design_init(gn_design *g, gn_fit_variant v, const gn_fit_data *d, const gn_fit_opts *o,
                    int f0r_fixed);

/* Nonlinear parameters (full αr, αt, η) from the fitted vector th[0..nth). */
void gn_design_theta(const gn_design *g, const double *th, double full[3]);

/* bsdf nonlinear parameters from full (αr, αt, η). */
void gn_design_nl(const gn_design *g, const double full[3], gn_walter_nl *nl);

/* The fitted columns at sample (i, o) for nl. */
void gn_design_cols(const gn_design *g, const gn_walter_nl *nl, const double i[3],
                    const double o[3], double *cols);

/* Basis coefficients (GN_WALTER_NCOL) from fitted coefficients c[0..ncol). */
void gn_design_coef(const gn_design *g, const double *c, double coef[GN_WALTER_NCOL]);

/* Whether data has reflection grazing information (θd > 60° samples above the group
 * median): f0r is determined. */
int gn_design_has_grazing(const gn_fit_data *d);

/* ------------------------------------------------------------------ metric.c */

/* Per-sample scale s so that the separable metric's residual is s·(f − y) (LOG: its
 * first-order weights √w·c/(1 + c·ylin), linearised at ylin). delta is REL's floor. */
double gn_metric_scale(gn_fit_metric m, const gn_fit_sample *x, double delta, double ylin);

/* LOG's linearisation point: max(y, y of the nearest neighbour), so that one corrupted
 * (negative or zero) value inside a peak does not get the weight of the diffuse floor. */
double gn_metric_ylin(const gn_fit_sample *all, const gn_fit_sample *x);

/* REL's floor: 0.1 × the median positive y of the training samples (1e-12 if none). */
double gn_metric_delta(const gn_fit_data *d);

/* The log residual term ln(1 + c·max(y,0)) and ln(1 + c·f), c = |cos θi|. */
static inline double gn_logt(double c, double v)
{
    return log1p(c * (v > 0.0 ? v : 0.0));
}

/* ------------------------------------------------------------------ project.c */

/* The VarPro problem on a list of samples: for θ, evaluate the columns, solve the exact
 * NNLS for c ≥ 0, residuals r = s·(Φc − y). */
typedef struct gn_vp {
    const gn_design *g;
    const gn_fit_sample *s;
    const size_t *idx; /* samples used */
    size_t n;
    double *scale;     /* s per used sample */
    double *cols;      /* n × ncol cache of the last evaluation */
    unsigned char *side; /* per used sample: 1 reflection, 2 transmission */
    double *tmp, *rp, *rm; /* perturbed columns and residuals (finite differences) */
    int nthreads;
    long evals;
} gn_vp;

int gn_vp_init(gn_vp *vp, const gn_design *g, const gn_fit_data *d, const size_t *idx, size_t n,
               gn_fit_metric metric, double delta, int nthreads);
void gn_vp_free(gn_vp *vp);

/* Projected cost ½‖r‖² at th (fitted nonlinear vector); c (may be NULL) gets the NNLS
 * coefficients; r (may be NULL) the residuals. */
double gn_vp_eval(gn_vp *vp, const double *th, double *c, double *r);

/* Re-evaluate only the columns of the given sides (1 reflection, 2 transmission; the
 * others keep the cached values of the last evaluation) and return the projected cost:
 * the grid varies one side's parameters at a time. */
double gn_vp_eval_sides(gn_vp *vp, const double *th, unsigned sides);

/* Bounded trust-region solve of the projected problem from th (in place). */
int gn_vp_solve(gn_vp *vp, double *th, int max_iter, double ftol, gn_lsq_summary *sum);

/* ------------------------------------------------------------------ grid.c */

/* Scan the projected cost of vp on the log-spaced grid and write up to kmax distinct
 * starts (fitted-vector order) into starts; returns how many. */
int gn_grid_starts(gn_vp *vp, const gn_fit_opts *o, double starts[][3], int kmax);

/* ------------------------------------------------------------------ polish.c */

/* All identifiable parameters p[GN_FP_N] (active ones fitted) in the LOG metric (or a
 * separable one with the VarPro scales), optional Cauchy loss; bounded solve. */
typedef struct gn_full {
    const gn_design *g;
    const gn_fit_sample *s;
    const size_t *idx;
    size_t n;
    gn_fit_metric metric;
    double *scale;       /* separable metrics */
    double robust;       /* Cauchy scale, 0 none */
    int np;              /* active parameters */
    int fp[GN_FP_N];     /* their GN_FP_* index */
    double base[GN_FP_N];/* values of the inactive ones */
    int nthreads;
} gn_full;

int gn_full_init(gn_full *f, const gn_design *g, const gn_fit_data *d, const size_t *idx,
                 size_t n, gn_fit_metric metric, double delta, double robust, int nthreads);
void gn_full_free(gn_full *f);

/* Pack / unpack the active parameters. */
void gn_full_pack(const gn_full *f, const double p[GN_FP_N], double *x);
void gn_full_unpack(const gn_full *f, const double *x, double p[GN_FP_N]);

/* Residuals (n) and Jacobian (n × np, may be NULL) at x. */
int gn_full_eval(gn_full *f, const double *x, double *r, double *jac);

/* Bounded solve from p (in place). */
int gn_full_solve(gn_full *f, double p[GN_FP_N], int max_iter, double ftol,
                  gn_lsq_summary *sum);

/* Column-scaled JᵀJ at p: rcond, and (if invertible) standard errors and correlations
 * (se[GN_FP_N], corr np × np over the active parameters, may be NULL). Returns rcond. */
double gn_full_covariance(gn_full *f, const double p[GN_FP_N], double se[GN_FP_N],
                          double *corr_at_eta);

/* ------------------------------------------------------------------ linalg.c */

/* Eigenvalues of a symmetric n × n matrix (cyclic Jacobi; A is destroyed), ascending. */
void gn_sym_eig(int n, double *A, double *ev);

/* Inverse of a symmetric positive definite n × n matrix by Cholesky (in place);
 * returns -1 if not positive definite. */
int gn_spd_inverse(int n, double *A);

/* Column-scaled JᵀJ (n × np row-major J) into A (np × np) and the scales d (1/√diag);
 * accumulates in parallel. */
void gn_jtj(const double *J, size_t n, int np, double *A, double *d, int nthreads);

/* ------------------------------------------------------------------ flags.c */

/* Fill the diagnostic flags, notes and figures of r (model fitted) from the data. */
void gn_flags_eval(gn_fit_result *r, const gn_design *g, const gn_fit_data *d,
                   const gn_fit_opts *o);

/* Append a note line to r (printf-style). */
void gn_flag_note(gn_fit_result *r, unsigned flag, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* ------------------------------------------------------------------ misc */

double gn_fit_now(void);       /* monotonic seconds */
long gn_fit_peak_rss_kb(void); /* getrusage ru_maxrss */

/* A pseudo-random uniform in [0,1) from (index, seed): splitmix64. */
double gn_hash_u01(uint64_t index, uint64_t seed);

#endif
