/* test_norm_range.c — a 1:1e5 dynamic range: a narrow GGX lobe (αr 0.01, F = 1) on a dark
 * diffuse base (kd 0.02), θi 30°, a 2° × 4° grid plus a 0.05° patch over the peak, read
 * across seven gain ranges (full scales 0.01–10⁴ µA, each with its own dark offset). Both
 * ends must come out right: at the peak (f > 0.3 f_max) the median relative error and the
 * bias are below 1e-3; on the base (f < 3 f_min) the error is within the simulated noise
 * (median |f̂ − f|/σ_sim ≈ 0.674) and unbiased. */
#include "check.h"
#include "normtest.h"

#include <stdio.h>

#define DEG (M_PI / 180)

int main(void)
{
    const char *db = GN_BINARY_DIR "/test_norm_range.db";
    gn_walter_params p = {.model = GN_MODEL_WALTER,
                          .kd = 0.02,
                          .ksr = 1,
                          .f0r = 1,
                          .alpha_r = 0.01,
                          .kst = 0,
                          .f0t = 0.04,
                          .alpha_t = 0.25,
                          .eta_i = 1,
                          .eta_o = 1.5,
                          .kdt = 0};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    static const double ti[] = {30};
    cap_spec sp;
    cap_defaults(&sp);
    sp.model = &m;
    sp.n_inc = 1;
    sp.theta_i = ti;
    sp.both = 0;
    sp.dtheta = 2;
    sp.dphi = 4;
    sp.zoom_radius = 2;
    sp.zoom_step = 0.05;
    sp.ref_every = 10;
    sp.dark_every = 10;
    sp.seed = 5;
    cap_out co;
    CHECK(cap_build(db, &sp, &co) == 0);
    gn_norm_report rep;
    CHECK_MSG(gn_normalise_path(db, co.run, &rep, &e) == 0, "%s", e.msg);
    nt_set ns;
    CHECK(nt_load(db, co.run, 1, &ns) == 0 && ns.n == co.primary);
    double fmax = 0, fmin = INFINITY;
    int gains[CAP_MAXGAIN] = {0};
    for (size_t k = 0; k < ns.n; k++) {
        double f = cap_truth(&sp, 30, ns.v[k].x.theta, ns.v[k].x.phi);
        fmax = fmax > f ? fmax : f;
        fmin = fmin < f ? fmin : f;
        gains[ns.v[k].x.gain]++;
    }
    int ngains = 0;
    for (int g = 0; g < CAP_MAXGAIN; g++)
        ngains += gains[g] > 0;
    fprintf(stderr, "%zu samples, f %.3g–%.3g (1:%.3g), %d gain ranges\n", ns.n, fmin, fmax,
            fmax / fmin, ngains);
    CHECK(fmax / fmin > 1e5);
    CHECK(ngains >= 5);
    double *pr = malloc(ns.n * sizeof *pr), *bz = malloc(ns.n * sizeof *bz);
    size_t np = 0, nb = 0;
    double pw = 0, pws = 0, bw = 0, bws = 0;
    for (size_t k = 0; k < ns.n; k++) {
        const gn_sample *x = &ns.v[k].x;
        double f = cap_truth(&sp, 30, x->theta, x->phi);
        double cz = fabs(cos(x->theta * DEG));
        double L = cap_lamp(&sp, co.T, x->t);
        double s = L * sp.beam_integral * f * cz;
        double sd = sqrt(sp.dark_sd[x->gain] * sp.dark_sd[x->gain] + sp.shot * s);
        double sig = sd / (L * sp.beam_integral * cz), w = (f / sig) * (f / sig);
        if (f > 0.3 * fmax) {
            pr[np++] = fabs(x->v[0] / f - 1);
            pw += w * (x->v[0] / f - 1), pws += w;
        } else if (f < 3 * fmin) {
            bz[nb++] = fabs(x->v[0] - f) / sig;
            bw += w * (x->v[0] / f - 1), bws += w;
        }
    }
    double mp = nt_median(pr, np), mb = nt_median(bz, nb);
    fprintf(stderr,
            "peak: %zu samples, median rel err %.3g, bias %.3g; base: %zu samples, "
            "median |z| %.4f, bias %.3g ± %.2g\n",
            np, mp, pw / pws, nb, mb, bw / bws, 1 / sqrt(bws));
    CHECK(np > 100 && nb > 500);
    CHECK(mp < 1e-3 && fabs(pw / pws) < 1e-3);
    CHECK(mb > 0.6 && mb < 0.76);
    CHECK(fabs(bw / bws) < 4 / sqrt(bws) + 1e-3);
    free(pr), free(bz), free(ns.v);
    cap_remove(db);
    return check_done("test_norm_range");
}
