/* test_bsdf_recip.c — reciprocity where the models have it: every reflection lobe and
 * Lambert are symmetric, f(i,o) = f(o,i), on both sides; the thin-sheet lobe is
 * symmetric too; the physical refraction lobe is in the radiance convention and obeys the
 * generalised reciprocity f(i,o)/n_o² = f(o,i)/n_i² (n = 1 front, η back; Veach 1997),
 * and is NOT plainly symmetric (the ratio is η²). The WalterBSDF.cal lobe obeys neither. */
#include "bsdf.h"
#include "bsdf_tu.h"
#include "check.h"

#include <stdint.h>

static uint64_t rs = 0x2545F4914F6CDD1Dull;

static void rdir(double v[3])
{
    tu_rdir(&rs, v);
}

/* |a − b| ≤ tol·max(|a|,|b|) + tiny */
static int close_rel(double a, double b, double tol)
{
    return fabs(a - b) <= tol * fmax(fabs(a), fabs(b)) + 1e-300;
}

int main(void)
{
    double worst_sym = 0, worst_gen = 0;
    int n_sym = 0, n_gen = 0, n_plain_fail = 0, n_cal_fail = 0, n_cal = 0;
    static const double etas[] = { 1.5, 1 + 1e-4, 3, 1 / 1.5 };
    for (int e = 0; e < 4; e++)
        for (int m = 0; m < 4; m++) {
            gn_walter_params p = { .model = (gn_model)m, .kd = 0.1, .ksr = 0.9, .f0r = 0.04,
                                   .alpha_r = 0.2, .alpha_rx = 0.05, .alpha_ry = 0.3, .kst = 0.8,
                                   .f0t = 0.04, .alpha_t = 0.3, .eta_i = 1, .eta_o = etas[e],
                                   .kdt = 0.05 };
            gn_walter w;
            CHECK(gn_walter_init(&w, &p, NULL) == 0);
            for (int k = 0; k < 20000; k++) {
                double i[3], o[3], a[GN_WALTER_NCOL], b[GN_WALTER_NCOL];
                rdir(i);
                rdir(o);
                CHECK(gn_walter_basis(&w.nl, i, o, a) == 0);
                CHECK(gn_walter_basis(&w.nl, o, i, b) == 0);
                int refl = i[2] * o[2] > 0;
                if (refl || w.nl.tlobe == GN_TLOBE_THIN || w.nl.tlobe == GN_TLOBE_NONE) {
                    /* plain symmetry of every column (and so of f) */
                    for (int c = 0; c < GN_WALTER_NCOL; c++) {
                        double d = fabs(a[c] - b[c]) / fmax(fmax(fabs(a[c]), fabs(b[c])), 1e-300);
                        worst_sym = fmax(worst_sym, d);
                        CHECK_MSG(close_rel(a[c], b[c], 1e-12), "model %d col %d: %.17g vs %.17g",
                                  m, c, a[c], b[c]);
                    }
                    n_sym++;
                    continue;
                }
                CHECK(a[GN_COL_KDT] == b[GN_COL_KDT]);
                double ni = i[2] > 0 ? 1 : etas[e], no = o[2] > 0 ? 1 : etas[e];
                double fa = a[GN_COL_T], fb = b[GN_COL_T];
                if (w.nl.tlobe == GN_TLOBE_WALTER) {
                    /* generalised reciprocity of the radiance BTDF */
                    double l = fa / (no * no), r = fb / (ni * ni);
                    if (fa > 0 || fb > 0) {
                        worst_gen = fmax(worst_gen, fabs(l - r) / fmax(l, r));
                        n_gen++;
                        if (!close_rel(fa, fb, 1e-3))
                            n_plain_fail++;
                    }
                    CHECK_MSG(close_rel(l, r, 1e-12), "eta %g: f(i,o)/no^2 %.17g f(o,i)/ni^2 %.17g",
                              etas[e], l, r);
                } else if (fa > 0 || fb > 0) { /* CAL */
                    n_cal++;
                    if (!close_rel(fa / (no * no), fb / (ni * ni), 1e-6) && !close_rel(fa, fb, 1e-6))
                        n_cal_fail++;
                }
            }
        }
    printf("symmetric pairs %d: max rel |f(i,o) - f(o,i)| %.2e; refraction pairs %d: max rel "
           "|f(i,o)/no^2 - f(o,i)/ni^2| %.2e, plainly asymmetric: %d; cal pairs %d, reciprocal in "
           "neither form: %d\n",
           n_sym, worst_sym, n_gen, worst_gen, n_plain_fail, n_cal, n_cal_fail);
    CHECK(n_gen > 1000 && n_plain_fail > n_gen / 2);
    CHECK(n_cal_fail > n_cal / 10);
    return check_done("test_bsdf_recip");
}
