/* test_ralb_albedo.c — reflection albedo of the interpolant at grazing incidence. First
 * gn_ip_fill_hole's grazing fill on a hand-made flat set (BSDF 1 on a θo/φo grid to 80°):
 * what it adds and where, derived by hand. Then R(θi) of the walter-iso interpolant
 * (gen_mountain's set: pgII scan to θo 82.5°, peak patch to 84.6° at θi 75°) against
 * gn_walter_albedo's quadrature of the exact model within 2 % at every measured θi, and
 * the truth.txt errors no worse than before the fill. On main before the fill R(75°) was
 * −2.2 % (the lobes kept 58 % of the 4.5 % of the albedo beyond θo 85°). */
#include "check.h"
#include "../interp/interp_tu.h"
#include "../../interp/internal.h"

#include <stdlib.h>

#define DEG (M_PI / 180)

/* The flat set: θo 0.5 … 79.5° in 1° rows, φo every 2°; y 1, w the cell's solid angle. */
static size_t flat_set(double (**o)[3], double **y, double **w)
{
    size_t n = 80 * 180, k = 0;
    *o = malloc(n * sizeof **o);
    *y = malloc(n * sizeof **y);
    *w = malloc(n * sizeof **w);
    if (!*o || !*y || !*w)
        return 0;
    for (int a = 0; a < 80; a++)
        for (int b = 0; b < 180; b++, k++) {
            double th = (a + 0.5) * DEG, ph = (b + 0.5) * 2 * DEG;
            (*o)[k][0] = sin(th) * cos(ph);
            (*o)[k][1] = sin(th) * sin(ph);
            (*o)[k][2] = cos(th);
            (*y)[k] = 1;
            (*w)[k] = (cos(a * DEG) - cos((a + 1) * DEG)) * 2 * DEG;
        }
    return n;
}

static void fill_by_hand(void)
{
    const double spec[3] = {-sin(75 * DEG), 0, cos(75 * DEG)};
    for (int graze = 0; graze < 2; graze++) {
        double(*o)[3], *y, *w;
        size_t n0 = flat_set(&o, &y, &w), n = n0, added = 0;
        int borrowed = 0;
        CHECK(n0 == 14400);
        if (!n0)
            return;
        CHECK(gn_ip_fill_hole(spec, &o, &y, &w, &n, &added, 2, graze ? 25 * DEG : 0, NULL, NULL,
                              &borrowed) == 0);
        CHECK(n == n0 + added);
        size_t beyond = 0, bad = 0;
        double far = 0, thmax = 0;
        for (size_t k = n0; k < n; k++) {
            double c = gn_ip_dot(o[k], spec), th = acos(o[k][2]) / DEG;
            far = fmax(far, acos(c > 1 ? 1 : c) / DEG);
            thmax = fmax(thmax, th);
            bad += !(o[k][2] > 0) || fabs(y[k] - 1) > 1e-9; /* flat data: 1 everywhere */
            beyond += th > 80.6;
        }
        fprintf(stderr,
                "fill %s: added %zu, %zu past θo 80.6°, farthest %.2f° from the peak, "
                "θo max %.2f°\n",
                graze ? "with grazing" : "hole only", added, beyond, far, thmax);
        CHECK(bad == 0);
        if (graze) {
            /* by hand: past the edge (θo 79.5°) out to 25° from the peak at θo 75°, up to
             * θo 89°: a band ≈ 9° × 50° of azimuth, tens of 0.3° ring points per degree² */
            CHECK(beyond > 1000);
            CHECK(far <= 25.2);
            CHECK(thmax <= 89.0 + 1e-9);
        } else {
            /* the hole's radius only: rh (≤ 1°, the grid's spacing) + 6° */
            CHECK(far <= 7.2);
        }
        free(o);
        free(y);
        free(w);
    }
}

int main(void)
{
    fill_by_hand();

    gn_fit_data d;
    gn_walter_params p;
    gn_walter m;
    gn_interp *ip = tu_build_set("walter-iso", &d, &p, &m);
    if (!ip)
        return check_done("test_ralb_albedo");

    /* R(θi) at the measured incidences (the data's reflection groups: 0 … 75° by hand) */
    size_t nr = 0;
    for (size_t g = 0; g < d.ngroups; g++) {
        if (d.groups[g].hemisphere != 'r')
            continue;
        double i[3], R, T, Rm, Tm;
        gn_dir_from_pab(d.groups[g].theta_i, d.groups[g].phi_i, i);
        gn_interp_albedo(ip, i, &R, &T);
        CHECK(gn_walter_albedo(&m, i, 64, &Rm, &Tm) == 0);
        fprintf(stderr, "albedo θi %4.1f: R %.5f / %.5f (%+.2f %%)\n", d.groups[g].theta_i, R, Rm,
                100 * (R / Rm - 1));
        CHECK_NEAR(R, Rm, 0.02, 0);
        nr++;
    }
    CHECK(nr == 6);

    /* held-out truth no worse than before the fill (R rel 0.0333, log 0.0783; T unchanged) */
    tu_err r = {0}, t = {0};
    CHECK(tu_truth(ip, "walter-iso", &r, &t) == 6000);
    fprintf(stderr, "truth: R rel %.4f log %.4f | T rel %.4f log %.4f\n", tu_rel(&r), tu_log(&r),
            tu_rel(&t), tu_log(&t));
    CHECK(tu_rel(&r) <= 0.0333);
    CHECK(tu_log(&r) <= 0.0783);
    CHECK(tu_rel(&t) <= 0.03);
    CHECK(tu_log(&t) <= 0.35);
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_ralb_albedo");
}
