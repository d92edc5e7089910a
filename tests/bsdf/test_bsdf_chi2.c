/* test_bsdf_chi2.c — the sampler against its pdf and the evaluator. For each configuration
 * (fixed seed): draw N directions, histogram them on a (θo, φo) grid over the whole
 * sphere, integrate gn_walter_pdf over every cell (Gauss–Legendre K×K), pool cells with
 * fewer than 5 expected samples, and require the χ² p-value above 0.01/configs (as
 * Mitsuba's chi2 test); also sample.pdf = gn_walter_pdf, sample.f = gn_walter_value, and
 * the Monte Carlo albedo E[f|cos θo|/pdf] on each side against gn_walter_albedo. */
#include "bsdf.h"
#include "bsdf_tu.h"
#include "check.h"

#include <stdint.h>
#include <string.h>

static uint64_t rng = 0x853C49E6748FEA9Bull;

static double urand(void)
{
    uint64_t z = (rng += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

/* Regularised upper incomplete gamma Q(a, x): series for P when x < a + 1, otherwise a
 * continued fraction (modified Lentz). */
static double gamma_q(double a, double x)
{
    if (x <= 0)
        return 1;
    double lg = lgamma(a), pre = exp(-x + a * log(x) - lg);
    if (x < a + 1) {
        double ap = a, del = 1 / a, sum = del;
        for (int n = 0; n < 10000; n++) {
            ap += 1;
            del *= x / ap;
            sum += del;
            if (fabs(del) < fabs(sum) * 1e-15)
                break;
        }
        return 1 - sum * pre;
    }
    double b = x + 1 - a, c = 1e300, d = 1 / b, h = d;
    for (int n = 1; n < 10000; n++) {
        double an = -n * (n - a);
        b += 2;
        d = an * d + b;
        if (fabs(d) < 1e-300)
            d = 1e-300;
        c = b + an / c;
        if (fabs(c) < 1e-300)
            c = 1e-300;
        d = 1 / d;
        double del = d * c;
        h *= del;
        if (fabs(del - 1) < 1e-15)
            break;
    }
    return pre * h;
}


enum { NT = 36, NP = 72 };

typedef struct {
    const char *name;
    gn_walter_params p;
    double theta_i, phi_i;
    int K;
} config;

static int n_configs;

static void run(const config *cf, long N)
{
    gn_walter m;
    gn_err err;
    gn_err_clear(&err);
    CHECK_MSG(gn_walter_init(&m, &cf->p, &err) == 0, "%s: %s", cf->name, err.msg);
    double i[3];
    gn_dir_from_pab(cf->theta_i, cf->phi_i, i);

    static double obs[NT * NP], expd[NT * NP];
    memset(obs, 0, sizeof obs);
    long lost = 0, bad_pdf = 0, bad_f = 0;
    double sr = 0, sr2 = 0, st = 0, st2 = 0;
    for (long k = 0; k < N; k++) {
        double u[3] = { urand(), urand(), urand() };
        gn_bsdf_sample s;
        CHECK(gn_walter_sample(&m, i, u, &s) == 0);
        double wr = 0, wt = 0;
        if (s.lobe == GN_LOBE_NONE) {
            lost++;
        } else {
            double t, ph;
            gn_dir_to_pab(s.o, &t, &ph);
            int a = (int)(t / 180 * NT), b = (int)(ph / 360 * NP);
            a = a < 0 ? 0 : a >= NT ? NT - 1 : a;
            b = b < 0 ? 0 : b >= NP ? NP - 1 : b;
            obs[a * NP + b] += 1;
            if (s.pdf != gn_walter_pdf(&m, i, s.o))
                bad_pdf++;
            if (s.f != gn_walter_value(&m, i, s.o))
                bad_f++;
            double w = s.f * fabs(s.o[2]) / s.pdf;
            if (s.o[2] * i[2] > 0)
                wr = w;
            else
                wt = w;
        }
        sr += wr, sr2 += wr * wr, st += wt, st2 += wt * wt;
    }
    CHECK(bad_pdf == 0 && bad_f == 0);

    /* expected counts: ∫ pdf over each cell */
    double gx[32], gw[32];
    tu_gauss01(cf->K, gx, gw);
    double total = 0;
    for (int a = 0; a < NT; a++)
        for (int b = 0; b < NP; b++) {
            double t0 = M_PI * a / NT, dt = M_PI / NT, p0 = 2 * M_PI * b / NP, dp = 2 * M_PI / NP;
            double sum = 0;
            for (int x = 0; x < cf->K; x++) {
                double t = t0 + dt * gx[x], sn = sin(t), cs = cos(t);
                for (int y = 0; y < cf->K; y++) {
                    double ph = p0 + dp * gx[y];
                    double o[3] = { sn * cos(ph), sn * sin(ph), cs };
                    sum += gw[x] * gw[y] * sn * gn_walter_pdf(&m, i, o);
                }
            }
            expd[a * NP + b] = sum * dt * dp * N;
            total += sum * dt * dp;
        }

    /* pool cells with < 5 expected into one, add the lost-sample cell, χ² */
    double chi2 = 0, pool_o = 0, pool_e = 0;
    int dof = 0;
    for (int c = 0; c < NT * NP; c++) {
        if (expd[c] < 5) {
            pool_o += obs[c];
            pool_e += expd[c];
            continue;
        }
        chi2 += (obs[c] - expd[c]) * (obs[c] - expd[c]) / expd[c];
        dof++;
    }
    pool_o += lost;
    pool_e += N * (1 - total);
    if (pool_e >= 5) {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        dof++;
    }
    double pval = gamma_q(0.5 * (dof - 1), 0.5 * chi2);
    double thr = 0.01 / n_configs;

    double R, T;
    CHECK(gn_walter_albedo(&m, i, 64, &R, &T) == 0);
    double mr = sr / N, mt = st / N;
    double er = sqrt(fmax(sr2 / N - mr * mr, 0) / N), et = sqrt(fmax(st2 / N - mt * mt, 0) / N);
    printf("%-24s N %ld cells %4d chi2 %8.1f p %.3f | lost %.4f (pdf says %.4f) | R %.5f mc %.5f"
           "+-%.5f | T %.5f mc %.5f+-%.5f\n",
           cf->name, N, dof, chi2, pval, (double)lost / N, 1 - total, R, mr, er, T, mt, et);
    CHECK_MSG(pval > thr, "%s: chi2 p-value %.3g below %.3g", cf->name, pval, thr);
    CHECK_MSG(fabs(mr - R) <= 5 * er + 1e-4, "%s: MC R %.6f vs quadrature %.6f", cf->name, mr, R);
    CHECK_MSG(fabs(mt - T) <= 5 * et + 1e-4, "%s: MC T %.6f vs quadrature %.6f", cf->name, mt, T);
}

int main(void)
{
    gn_walter_params base = { .model = GN_MODEL_WALTER, .kd = 0.2, .ksr = 0.9, .f0r = 0.04,
                              .alpha_r = 0.3, .kst = 0.85, .f0t = 0.04, .alpha_t = 0.3,
                              .eta_i = 1, .eta_o = 1.5, .kdt = 0.1 };
    config cfs[8];
    int n = 0;
    cfs[n++] = (config){ "walter 35deg", base, 35, 20, 8 };
    cfs[n++] = (config){ "walter from the back", base, 145, 20, 8 };
    config c = { "walter grazing 80deg", base, 80, 0, 8 };
    c.p.alpha_r = c.p.alpha_t = 0.2;
    cfs[n++] = c;
    c = (config){ "walter narrow 0.05/0.08", base, 20, 0, 16 };
    c.p.alpha_r = 0.05, c.p.alpha_t = 0.08, c.p.eta_o = 1.3;
    cfs[n++] = c;
    c = (config){ "walter T only", base, 45, 0, 16 };
    c.p.kd = c.p.ksr = c.p.kdt = 0, c.p.alpha_t = 0.2;
    cfs[n++] = c;
    c = (config){ "thin 60deg", base, 60, 0, 8 };
    c.p.model = GN_MODEL_THIN, c.p.alpha_r = 0.2, c.p.alpha_t = 0.4, c.p.kdt = 0.05;
    cfs[n++] = c;
    c = (config){ "thin from the back", c.p, 130, 200, 8 };
    cfs[n++] = c;
    c = (config){ "aniso 0.1/0.4", base, 50, 30, 8 };
    c.p.model = GN_MODEL_ANISO, c.p.kd = 0.05, c.p.alpha_rx = 0.1, c.p.alpha_ry = 0.4;
    cfs[n++] = c;
    n_configs = n;
    for (int k = 0; k < n; k++)
        run(&cfs[k], 200000);

    /* contract: the cal variant cannot be sampled, nothing to sample is an error */
    gn_walter_params pc = base;
    pc.model = GN_MODEL_WALTER_CAL;
    gn_walter m;
    CHECK(gn_walter_init(&m, &pc, NULL) == 0);
    double i[3] = { 0, 0, 1 }, u[3] = { 0.5, 0.5, 0.5 };
    gn_bsdf_sample s;
    CHECK(gn_walter_sample(&m, i, u, &s) == GN_EINVAL && s.lobe == GN_LOBE_NONE);
    gn_walter_params pz = base;
    pz.kd = pz.ksr = pz.kst = pz.kdt = 0;
    CHECK(gn_walter_init(&m, &pz, NULL) == 0);
    CHECK(gn_walter_sample(&m, i, u, &s) == GN_EINVAL);
    return check_done("test_bsdf_chi2");
}
