/* bench_fit.c — the Walter fit's figures (issue §5, DESIGN.md §8): N simulated samples
 * (default 1 M; the walter-iso truth, 6 incidences, Fibonacci hemispheres + peak zoom scans,
 * 1 % multiplicative + additive noise), solid-angle weights, 10 % held out; then the reduced
 * fit (grid + 4 starts + refine + log polish) and the naive 9-parameter fit from a generic
 * start, in the same run. Prints time, held-out errors, parameters and the reciprocal
 * condition of each problem. Target: reduced ≤ 10 s on 2 cores and a lower held-out error.
 * usage: bench_fit [N=1000000] [naive_max_iter=50] */
#include "fit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void print_params(const char *tag, const gn_walter_params *p)
{
    printf("%-8s kd %.5f ksr %.5f f0r %.5f alpha_r %.6f kst %.5f f0t %.5f alpha_t %.6f "
           "eta_i %.5f eta_o %.5f (eta %.5f, kst(1-f0t) %.5f)\n",
           tag, p->kd, p->ksr, p->f0r, p->alpha_r, p->kst, p->f0t, p->alpha_t, p->eta_i, p->eta_o,
           p->eta_o / p->eta_i, p->kst * (1 - p->f0t));
}

/* One data set: synthesise from truth, fit reduced and naive, print the figures.
 * Returns 1 when the reduced fit met both targets, 0 when not, -1 on an error. */
static int run_case(const char *name, const gn_walter_params *tp, long n, int naive_iter)
{
    gn_err e;
    gn_err_clear(&e);
    gn_walter_params truth = *tp;
    printf("== %s\n", name);
    gn_walter m;
    if (gn_walter_init(&m, &truth, &e)) {
        fprintf(stderr, "bench_fit: %s\n", e.msg);
        return -1;
    }
    const double ti[] = {0, 15, 30, 45, 60, 75};
    /* per group: n_dir Fibonacci + n_zoom; 12 groups, ~5 % lost to the blind cone/θo cut */
    int per = (int)(n / 12);
    gn_fit_synth_spec sp = {ti, NULL, 6, (int)(per * 0.92), (int)(per * 0.12), 5.0, 6.0, 85,
                            0.01, 1e-4, 0, 2024};
    gn_fit_data d;
    gn_fit_data_init(&d);
    double t0 = now();
    if (gn_fit_synth(&d, &m, &sp, &e) || gn_fit_data_weights(&d, 8, &e)) {
        fprintf(stderr, "bench_fit: %s\n", e.msg);
        return -1;
    }
    gn_fit_data_hold_out(&d, 0.1, 1);
    double t1 = now();
    printf("data: %zu samples in %zu groups (%zu negatives), synthesis + k-d tree weights %.2f s\n",
           d.n, d.ngroups, d.negatives, t1 - t0);

    gn_fit_opts o;
    gn_fit_opts_default(&o);
    gn_fit_result r;
    if (gn_fit_walter(&d, &o, &r, &e)) {
        fprintf(stderr, "bench_fit: %s\n", e.msg);
        return -1;
    }
    printf("reduced: %.2f s wall (grid %.2f, %d starts %.2f, refine %.2f/%d it, polish %.2f/%d "
           "it; %zu samples in the start stage, %zu fitted), %d threads, peak RSS %ld MB\n",
           r.seconds, r.seconds_grid, r.nstarts, r.seconds_starts, r.seconds_refine,
           r.iter_refine, r.seconds_polish, r.iter_polish, r.n_fit_stage, r.n_train, o.nthreads,
           r.peak_rss_kb / 1024);
    printf("reduced: held-out rel-RMS %.5f log-RMS %.6f (%zu samples), rcond %.3g, flags 0x%x\n",
           r.held.rel_rms, r.held.log_rms, r.held.n, r.rcond, r.flags);
    print_params("truth", &truth);
    print_params("reduced", &r.params);

    gn_walter_params p = {0};
    p.model = GN_MODEL_WALTER;
    p.kd = 0.1, p.ksr = 0.5, p.f0r = 0.5, p.alpha_r = 0.2, p.kst = 0.5, p.f0t = 0.5;
    p.alpha_t = 0.3, p.eta_i = 1.0, p.eta_o = 1.3; /* a generic guess, not the truth's ratio */
    gn_fit_naive_result nr;
    if (gn_fit_naive(&d, &p, naive_iter, o.nthreads, &nr, &e)) {
        fprintf(stderr, "bench_fit: %s\n", e.msg);
        return -1;
    }
    gn_walter mn;
    gn_err_clear(&e);
    gn_fit_errors ne = {0, NAN, NAN};
    if (gn_walter_init(&mn, &p, &e) == 0)
        ne = gn_fit_errors_of(&d, &mn, 1);
    printf("naive:   %.2f s wall, %d iterations (max %d), %s, rcond %.3g\n", nr.seconds,
           nr.iterations, naive_iter, nr.converged ? "converged" : "not converged", nr.rcond);
    printf("naive:   held-out rel-RMS %.5f log-RMS %.6f\n", ne.rel_rms, ne.log_rms);
    print_params("naive", &p);
    printf("summary %s: reduced %.2f s, held-out rel-RMS %.5f | naive %.2f s, rel-RMS %.5f | "
           "target <= 10 s: %s, lower error: %s\n",
           name, r.seconds, r.held.rel_rms, nr.seconds, ne.rel_rms, r.seconds <= 10 ? "yes" : "no",
           r.held.rel_rms < ne.rel_rms ? "yes" : "no");
    int ok = r.seconds <= 10 && r.held.rel_rms < ne.rel_rms;
    gn_fit_result_free(&r);
    gn_fit_data_free(&d);
    return ok;
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 1000000;
    int naive_iter = argc > 2 ? atoi(argv[2]) : 50;
    /* The walter-iso truth, and a near-specular sheet (peaks ~1e6 × the floor) where the
     * redundant 9-parameter problem has to find a narrow valley from a generic start. */
    gn_walter_params base = {.model = GN_MODEL_WALTER, .kd = 0.02, .ksr = 0.9, .f0r = 0.04,
                             .alpha_r = 0.08, .alpha_rx = 0.08, .alpha_ry = 0.08, .kst = 0.85,
                             .f0t = 0.04, .alpha_t = 0.15, .eta_i = 1, .eta_o = 1.5};
    gn_walter_params spec = {.model = GN_MODEL_WALTER, .kd = 0.03, .ksr = 1.0, .f0r = 0.04,
                             .alpha_r = 0.001, .alpha_rx = 0.001, .alpha_ry = 0.001, .kst = 0.9,
                             .f0t = 0.04, .alpha_t = 0.002, .eta_i = 1, .eta_o = 1.25};
    int a = run_case("base (walter-iso truth)", &base, n, naive_iter);
    int b = run_case("near-specular (alpha 1e-3 / 2e-3, eta 1.25)", &spec, n, naive_iter);
    return a < 0 || b < 0 ? 1 : 0;
}
