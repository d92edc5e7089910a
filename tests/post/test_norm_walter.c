/* test_norm_walter.c — a synthetic capture of a walter-iso-like sample (kd 0.05, ksr 0.2,
 * f0r 0.04, αr 0.15, kst 0.5, αt 0.25, η 1.5) at θi 30° and 60°, both hemispheres, on a
 * dense 1° × 2° grid, with 5 % lamp drift over the run, dark offsets that differ per gain
 * range, dark read noise and shot noise; once with a monitor that tracks the lamp exactly
 * (and a 1 % wiggle on the lamp that only the monitor can follow), once without a monitor
 * (references alone). Against the truth (the model × the known lamp, evaluated here):
 *   - the median relative error is within the simulated noise, |z| = |f̂ − f|/σ_sim has
 *     median ≈ 0.674 (a bias or a wrong scale moves it), the stored σ matches σ_sim;
 *   - the hemispherical albedo Σ f̂ |cos θo| ΔΩ is within 0.5 % of the model's albedo by
 *     this test's own quadrature (itself checked against bsdf's);
 *   - drift: f̂/f has no trend in time (weighted line: slope ≈ 0 within 4 σ + 5e-4 and
 *     below 2e-3 per run) and no structure (20 time bins each ≈ 1), while the raw signal shows
 *     the 5 % drift (so the check can fail). */
#include "check.h"
#include "normtest.h"

#include <stdio.h>

#define DEG (M_PI / 180)

static gn_walter model(void)
{
    gn_walter_params p = cap_walter_params;
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    if (gn_walter_init(&m, &p, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        exit(1);
    }
    return m;
}

/* Albedo of light from (θi, 0) into one hemisphere by this test's own quadrature:
 * midpoint rule in cos θo (2000 cells; the transmission lobe has a kink where χ⁺ cuts it,
 * which Gauss–Legendre would converge on slowly) × uniform φo (720 nodes, exact for the
 * smooth periodic integrand). Measured against a 8000-cell run: ≤ 2e-5 relative. */
static double albedo_truth(const gn_walter *m, double ti, int trans)
{
    enum { N = 2000, M = 720 };
    double i[3], sum = 0;
    gn_dir_from_pab(ti, 0, i);
    for (int k = 0; k < N; k++) {
        double mu = (k + 0.5) / N, st = sqrt(1 - mu * mu);
        for (int j = 0; j < M; j++) {
            double ph = 2 * M_PI * (j + 0.5) / M;
            double o[3] = {st * cos(ph), st * sin(ph), trans ? -mu : mu};
            sum += gn_walter_value(m, i, o) * mu;
        }
    }
    return sum * (1.0 / N) * (2 * M_PI / M);
}

static void variant(int monitor)
{
    const char *db = GN_BINARY_DIR "/test_norm_walter.db";
    gn_walter m = model();
    static const double ti[] = {30, 60};
    cap_spec sp;
    cap_defaults(&sp);
    sp.model = &m;
    sp.n_inc = 2;
    sp.theta_i = ti;
    sp.monitor = monitor;
    sp.wiggle = monitor ? 0.01 : 0;
    sp.ref_every = 20;
    sp.dark_every = 30;
    sp.seed = monitor ? 11 : 12;
    cap_out co;
    CHECK(cap_build(db, &sp, &co) == 0);
    gn_err e;
    gn_err_clear(&e);
    gn_norm_report rep;
    CHECK_MSG(gn_normalise_path(db, co.run, &rep, &e) == 0, "%s", e.msg);
    CHECK(rep.streams == 4 && rep.samples == (int64_t)co.primary);
    CHECK(rep.monitor == monitor);
    CHECK(rep.references >= 4 && rep.dark_gains == sp.ngain);
    CHECK(rep.shot_known && rep.shot == sp.shot);
    fprintf(stderr, "monitor %d: %lld samples, %d references, %d darks, P %.4f–%.4f, %.3f s\n",
            monitor, (long long)rep.samples, rep.references, rep.darks, rep.p_min_rel,
            rep.p_max_rel, rep.seconds);
    CHECK(rep.p_max_rel - rep.p_min_rel > 0.03); /* the lamp drifted 5 % over the run */

    nt_set ns, raw;
    CHECK(nt_load(db, co.run, 1, &ns) == 0 && nt_load(db, co.run, 0, &raw) == 0);
    CHECK(ns.n == co.primary && raw.n == co.primary && ns.streams == 4);
    size_t n = ns.n < raw.n ? ns.n : raw.n;
    double *rel = malloc(n * sizeof *rel), *exp_rel = malloc(n * sizeof *rel);
    double *z = malloc(n * sizeof *rel), *zs = malloc(n * sizeof *rel),
           *sr = malloc(n * sizeof *rel);
    double *tx = malloc(n * sizeof *rel), *q = malloc(n * sizeof *rel),
           *qr = malloc(n * sizeof *rel), *wt = malloc(n * sizeof *rel),
           *lamp = malloc(n * sizeof *rel);
    double bins[20] = {0}, binw[20] = {0};
    double A[2][2] = {{0}}, wb = 0, wbs = 0;
    size_t nz = 0;
    for (size_t k = 0; k < n; k++) {
        const gn_sample *x = &ns.v[k].x, *r = &raw.v[k].x;
        CHECK(x->theta == r->theta && x->phi == r->phi && x->t == r->t);
        double f = cap_truth(&sp, ns.v[k].theta_i, x->theta, x->phi);
        double cz = fabs(cos(x->theta * DEG));
        double L = cap_lamp(&sp, co.T, x->t);
        double s = L * sp.beam_integral * f * cz;
        int g = x->gain;
        double sd = sqrt(sp.dark_sd[g] * sp.dark_sd[g] + sp.shot * s);
        double sig = sd / (L * sp.beam_integral * cz); /* σ of f̂ as simulated */
        int gi = (ns.v[k].theta_i == 60) * 2 + (ns.v[k].hemi == 't');
        double a0 = floor(x->theta) * DEG, a1 = a0 + sp.dtheta * DEG;
        double dom = fabs(cos(a0) - cos(a1)) * sp.dphi * DEG;
        A[gi / 2][gi % 2] += x->v[0] * cz * dom;
        if (!(f > 0))
            continue;
        rel[nz] = fabs(x->v[0] - f) / f;
        exp_rel[nz] = 0.6745 * sig / f;
        z[nz] = fabs(x->v[0] - f) / sig;
        zs[nz] = fabs(x->v[0] - f) / x->sigma;
        sr[nz] = x->sigma / sig;
        tx[nz] = x->t / co.T;
        q[nz] = x->v[0] / f;
        qr[nz] = (r->v[0] - sp.dark_off[g]) / (sp.beam_integral * f * cz);
        lamp[nz] = L;
        wt[nz] = (f / sig) * (f / sig);
        int b = (int)(tx[nz] * 20);
        b = b < 0 ? 0 : b > 19 ? 19 : b;
        bins[b] += wt[nz] * q[nz], binw[b] += wt[nz];
        wb += wt[nz] * (q[nz] - 1), wbs += wt[nz];
        nz++;
    }
    double mrel = nt_median(rel, nz), mexp = nt_median(exp_rel, nz);
    double mz = nt_median(z, nz), mzs = nt_median(zs, nz), msr = nt_median(sr, nz);
    fprintf(stderr,
            "  median rel err %.3g (noise %.3g), median |z| %.4f (stored σ %.4f), "
            "σ ratio %.4f\n",
            mrel, mexp, mz, mzs, msr);
    CHECK(mrel <= 1.15 * mexp);
    CHECK(mz > 0.62 && mz < 0.73);
    if (monitor) {
        CHECK(mzs > 0.62 && mzs < 0.73);
        CHECK(msr > 0.95 && msr < 1.05);
    } else {
        /* without a monitor the stored σ adds half the disagreement of the bracketing
         * references (≈ 0.5 % here, the drift between them): larger, never smaller */
        CHECK(mzs > 0.4 && mzs < 0.73);
        CHECK(msr > 1.0 && msr < 1.6);
    }
    double bias = wb / wbs, bias_se = 1 / sqrt(wbs);
    fprintf(stderr, "  weighted bias %.3g ± %.2g\n", bias, bias_se);
    CHECK(fabs(bias) < 4 * bias_se + 2e-4);

    /* hemispherical albedo */
    for (int a = 0; a < 2; a++)
        for (int h = 0; h < 2; h++) {
            double truth = albedo_truth(&m, ti[a], h), R, T;
            double i[3];
            gn_dir_from_pab(ti[a], 0, i);
            CHECK(gn_walter_albedo(&m, i, 0, &R, &T) == 0);
            CHECK_NEAR(truth, h ? T : R, 2e-4, 0); /* this quadrature agrees with bsdf's */
            fprintf(stderr, "  θi %g %c: albedo %.6f, truth %.6f (%+.3f %%)\n", ti[a],
                    h ? 't' : 'r', A[a][h], truth, 100 * (A[a][h] / truth - 1));
            CHECK(fabs(A[a][h] / truth - 1) < 0.005);
        }

    /* drift: flat after normalisation, 5 % before */
    double a0, b, sb, ar, br, sbr, al, bl, sbl;
    nt_line(tx, q, wt, nz, &a0, &b, &sb);
    nt_line(tx, qr, wt, nz, &ar, &br, &sbr);
    nt_line(tx, lamp, wt, nz, &al, &bl, &sbl);
    fprintf(stderr, "  slope of f̂/f over the run %.3g ± %.2g; raw %.4f (lamp %.4f)\n", b, sb, br,
            bl);
    /* 4 σ of the per-sample noise, + 5e-4 for the noise of the few references all the
     * samples between them share (not in sb); the drift itself is 0.05 */
    CHECK(fabs(b) < 4 * sb + 5e-4 && fabs(b) < 2e-3);
    CHECK(bl > 0.03 && fabs(br - bl) < 0.003); /* the raw data show the drift */
    int nbins = 0;
    for (int k = 0; k < 20; k++) {
        if (binw[k] == 0)
            continue; /* a reference scan or dark step took the whole bin */
        nbins++;
        double mq = bins[k] / binw[k], se = 1 / sqrt(binw[k]);
        CHECK_MSG(fabs(mq - 1) < 4 * se + 5e-4, "bin %d: %.5f ± %.2g", k, mq, se);
    }
    CHECK(nbins >= 12);
    free(lamp);
    free(rel), free(exp_rel), free(z), free(zs), free(sr), free(tx), free(q), free(qr), free(wt);
    free(ns.v), free(raw.v);
    cap_remove(db);
}

int main(void)
{
    variant(1);
    variant(0);
    return check_done("test_norm_walter");
}
