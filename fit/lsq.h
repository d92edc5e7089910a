/* lsq.h — private to fit/: the small extern "C" API of the Ceres bridge (lsq_ceres.cpp),
 * the only C++ in the project. A bounded nonlinear least-squares problem is one residual
 * vector r(x) ∈ R^nres over one parameter block x ∈ R^npar with box bounds; the C side
 * computes r and (optionally) the Jacobian, so the model stays in C and the bridge only
 * ferries. Ceres minimises ½‖r‖² with a trust-region method (LM or subspace dogleg), which
 * honours the bounds by projection. Kept this small so another backend could stand in. */
#ifndef GN_FIT_LSQ_H
#define GN_FIT_LSQ_H

#ifdef __cplusplus
extern "C" {
#endif

/* Residuals r[0..nres) at x; jac (row-major nres × npar) is NULL or to be filled.
 * Return 0, or non-zero when x cannot be evaluated (the step is rejected). */
typedef int (*gn_lsq_eval_fn)(void *user, const double *x, double *r, double *jac);

typedef struct gn_lsq_problem {
    int npar;
    long nres;
    const double *lo, *hi; /* npar bounds each (may be ±HUGE_VAL) */
    gn_lsq_eval_fn eval;
    void *user;
} gn_lsq_problem;

typedef struct gn_lsq_opts {
    int max_iter;
    double ftol, gtol, xtol; /* Ceres function, gradient and parameter tolerances */
    int dogleg;              /* 1: SUBSPACE_DOGLEG, 0: LEVENBERG_MARQUARDT */
} gn_lsq_opts;

typedef struct gn_lsq_summary {
    double initial_cost, final_cost; /* ½‖r‖² */
    int iterations;
    int converged; /* Ceres CONVERGENCE */
    int usable;    /* solution usable (converged or stopped at the iteration limit) */
    double seconds;
    char message[160];
} gn_lsq_summary;

/* Minimise ½‖r(x)‖² over lo ≤ x ≤ hi starting from x (clamped into the box); x holds the
 * result. Returns 0 when the solution is usable, -1 otherwise (s says why). */
int gn_lsq_solve(const gn_lsq_problem *p, const gn_lsq_opts *o, double *x, gn_lsq_summary *s);

#ifdef __cplusplus
}
#endif

#endif
