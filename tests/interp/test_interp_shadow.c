/* test_interp_shadow.c — a mirror peak narrower than the detector's shadow. At normal
 * incidence the pgII's shadow (here 6.5° about the incident direction, as bench_chain's
 * two-lobe set) hides the whole top of a GGX α 0.05 peak (half width 2α ≈ 5.7°); the hole
 * fit alone, its widths no narrower than the hole, set R(0°) 3.5 % low and f(0°, 0°) a
 * third low on that set. The widths are borrowed from the nearest incidence that sees its
 * peak (hole.c, peakfit.c). Checked:
 *  - gn_ip_peak_survey on an exact peak a/(1 + (x/bx)² + (y/by)²)² + c sampled on rings
 *    (widths 4° and 9°, between the grid's): widths within 2 %, a and c within 3 %; the
 *    same peak behind a 10° hole is "not seen";
 *  - an isotropic set (θi 0, 15, 30): the note names θi 15° as the donor; R(0°) within
 *    1.2 % of gn_walter_albedo's quadrature of the model; f(0°→θo) within 8 % of the long-
 *    double reference at θo 0, 2, 4°;
 *  - an anisotropic set (αx 0.05, αy 0.2) measured at θi 0, at θi 20° only at φi 90° and at
 *    θi 40°, φi 0 (beyond the donor search): the donor's plane is the surface's y axis, so
 *    its in-plane width is the y width at the pole; R(0°) and f along x and along y at θo
 *    3° (the widths on the wrong axes: y 24 % low);
 *  - a control with α 0.25 (peak wider than the shadow): no width borrowed, R(0°) within
 *    1.2 %. */
#include "check.h"
#include "interp_tu.h"
#include "../../interp/internal.h"

#include <stdlib.h>
#include <string.h>

#define DEG (M_PI / 180)

/* The exact peak on rings about spec = z: r from r0 to 14° in 0.25° steps. */
static void survey_exact(void)
{
    const double bx = tan(4 * DEG), by = tan(9 * DEG), a = 2, c = 0.1;
    for (int hole = 0; hole < 2; hole++) {
        double r0 = hole ? 10 * DEG : 0.1 * DEG, dr = 0.25 * DEG;
        size_t cap = 100000, n = 0;
        double(*o)[3] = malloc(cap * sizeof *o), *y = malloc(cap * sizeof *y),
        *w = malloc(cap * sizeof *w);
        CHECK(o && y && w);
        if (!o || !y || !w)
            return;
        for (double r = r0; r < 14 * DEG && n < cap; r += dr) {
            int na = (int)ceil(2 * M_PI * sin(r) / dr);
            for (int j = 0; j < na && n < cap; j++) {
                double ph = 2 * M_PI * (j + 0.5) / na;
                o[n][0] = sin(r) * cos(ph), o[n][1] = sin(r) * sin(ph), o[n][2] = cos(r);
                double u = tan(r) * cos(ph) / bx, v = tan(r) * sin(ph) / by, q = 1 + u * u + v * v;
                y[n] = a / (q * q) + c;
                w[n] = 2 * M_PI * (cos(r) - cos(r + dr)) / na;
                n++;
            }
        }
        const double z[3] = {0, 0, 1};
        ip_peak pk;
        int rc = gn_ip_peak_survey(z, (const double(*)[3])o, y, w, n, 2, &pk);
        if (!hole) {
            CHECK_MSG(rc == 0, "rc %d", rc);
            fprintf(stderr, "survey: widths %.3f° %.3f° (4, 9) a %.4f (2) c %.4f (0.1)\n",
                    atan(pk.bx) / DEG, atan(pk.by) / DEG, pk.a, pk.c);
            CHECK_NEAR(pk.bx, bx, 0.02, 0);
            CHECK_NEAR(pk.by, by, 0.02, 0);
            CHECK_NEAR(pk.a, a, 0.03, 0);
            CHECK_NEAR(pk.c, c, 0.03, 0);
        } else {
            CHECK_MSG(rc == 1, "a peak behind a 10° hole: rc %d", rc);
        }
        free(o), free(y), free(w);
    }
}

/* Build from the synthetic set of p at (th, ph) with a 6.5° shadow; 1 % noise. */
static gn_interp *build(const gn_walter_params *p, const double *th, const double *ph, int n,
                        gn_interp_stats *st)
{
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, p, &e) == 0);
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_synth_spec sp = {th, ph, n, 12000, 12000, 12, 6.5, 85, 0.01, 1e-4, 0, 7};
    gn_interp *ip = NULL;
    if (gn_fit_synth(&d, &m, &sp, &e) || gn_fit_data_weights(&d, 8, &e))
        CHECK_MSG(0, "%s", e.msg);
    else
        ip = tu_build(&d, st);
    gn_fit_data_free(&d);
    return ip;
}

/* The note of a borrowed width, or NULL. */
static const char *borrowed(const gn_interp_stats *st)
{
    for (int k = 0; k < st->nnotes; k++)
        if (strstr(st->notes[k], "narrower than the detector's shadow"))
            return st->notes[k];
    return NULL;
}

/* R(0°) against the quadrature; f at θo along azimuth phd against the reference. */
static void check_normal(const char *what, const gn_interp *ip, const gn_walter_params *p,
                         const double *tos, int nto, double phd)
{
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, p, &e) == 0);
    double i[3] = {0, 0, 1}, R, T, Rm, Tm;
    gn_interp_albedo(ip, i, &R, &T);
    CHECK(gn_walter_albedo(&m, i, 64, &Rm, &Tm) == 0);
    fprintf(stderr, "%s: R(0°) %.5f model %.5f (%+.2f %%)\n", what, R, Rm, 100 * (R / Rm - 1));
    CHECK_NEAR(R, Rm, 0.012, 0);
    for (int k = 0; k < nto; k++) {
        double t = tos[k] * DEG, o[3] = {sin(t) * cos(phd * DEG), sin(t) * sin(phd * DEG), cos(t)};
        double f = gn_interp_eval(ip, i, o), g = (double)ref_f(p, i, o);
        fprintf(stderr, "%s: f(0° → %.0f°, φ %.0f°) %.4f reference %.4f\n", what, tos[k], phd, f,
                g);
        CHECK_NEAR(f, g, 0.08, 0);
    }
}

int main(void)
{
    survey_exact();
    gn_interp_stats st;
    const double tos[] = {0, 2, 4};
    { /* isotropic */
        gn_walter_params p = {
            GN_MODEL_WALTER, 0.03, 0.5, 0.04, 0.05, 0.05, 0.05, 0, 0.04, 0.15, 1, 1.5, 0};
        const double th[] = {0, 15, 30};
        gn_interp *ip = build(&p, th, NULL, 3, &st);
        if (ip) {
            const char *nt = borrowed(&st);
            CHECK_MSG(nt && strstr(nt, "θi 0.0°") && strstr(nt, "seen at θi 15.0°"), "note %s",
                      nt ? nt : "(none)");
            check_normal("isotropic", ip, &p, tos, 3, 0);
            gn_interp_free(ip);
        }
    }
    { /* anisotropic, the donor in the y-z plane */
        gn_walter_params p = {GN_MODEL_ANISO, 0.02, 0.9, 0.04, 0.08, 0.05, 0.2, 0,
                              0.04,           0.15, 1,   1.5,  0};
        const double th[] = {0, 20, 40}, ph[] = {0, 90, 0}; /* quadrilateral */
        gn_interp *ip = build(&p, th, ph, 3, &st);
        if (ip) {
            const char *nt = borrowed(&st);
            CHECK_MSG(nt && strstr(nt, "seen at θi 20.0°"), "note %s", nt ? nt : "(none)");
            const double t3[] = {3};
            check_normal("anisotropic x", ip, &p, t3, 1, 0);
            check_normal("anisotropic y", ip, &p, t3, 1, 90);
            gn_interp_free(ip);
        }
    }
    { /* control: wider than the shadow */
        gn_walter_params p = {
            GN_MODEL_WALTER, 0.03, 0.5, 0.04, 0.25, 0.25, 0.25, 0, 0.04, 0.15, 1, 1.5, 0};
        const double th[] = {0, 15, 30};
        gn_interp *ip = build(&p, th, NULL, 3, &st);
        if (ip) {
            CHECK_MSG(!borrowed(&st), "borrowed for a wide peak: %s", borrowed(&st));
            check_normal("control", ip, &p, tos, 0, 0);
            gn_interp_free(ip);
        }
    }
    return check_done("test_interp_shadow");
}
