/* test_interp_peakpatch.c — a capture laid out like goniod's scan of a transmitting sample
 * (the built-in Walter sample, goniod run normalised): reflection on a Fibonacci grid with
 * a zoom about the mirror direction and a 3° detector shadow about the incident one;
 * transmission on rows of constant θo 4° apart (0.5° steps along a row) plus a small peak
 * patch 3.3° beyond the refracted peak (planned for another η). From θi = 30° the refracted
 * peak lies between two rows, 1.5–2.5° from the nearest sample: a band of the lobe fit's
 * finest cells sees no sample, and before the fix the least squares gave the lobes in it
 * amplitudes the rows do not constrain (T(30°) 1.58 on the real capture). Values come from
 * the long-double reference model of tests/bsdf/bsdf_ref.h (1 % noise); the interpolant's
 * R and T at every measured incidence are checked against gn_walter_albedo's quadrature
 * of the model (bsdf/, not interp/), and its BSDF at the refracted peak against the
 * reference value. */
#include "check.h"
#include "interp_tu.h"

#include <math.h>

#define DEG (M_PI / 180.0)

typedef struct lcg {
    uint64_t s;
} lcg;

static double u01(lcg *g)
{
    g->s = g->s * 6364136223846793005ull + 1442695040888963407ull;
    return ((g->s >> 11) + 0.5) / 9007199254740992.0;
}

static double gauss(lcg *g)
{
    return sqrt(-2 * log(u01(g))) * cos(2 * M_PI * u01(g));
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

typedef struct cap {
    gn_fit_data *d;
    const gn_walter_params *p;
    double i[3];
    lcg g;
    int fails;
} cap;

static void put(cap *c, int gid, const double o[3])
{
    gn_err e;
    gn_err_clear(&e);
    if (fabs(o[2]) < cos(85 * DEG) || dot3(o, c->i) > cos(3 * DEG))
        return; /* grazing, or the detector's shadow */
    double y = ref_f(c->p, c->i, o) * (1 + 0.01 * gauss(&c->g));
    double th, ph;
    gn_dir_to_pab(o, &th, &ph);
    c->fails += gn_fit_data_add(c->d, gid, th, ph, y, GN_FIT_BSDF, &e) != 0;
}

/* n Fibonacci directions on the hemisphere of sign zs. */
static void grid(cap *c, int gid, double zs, int n)
{
    const double golden = M_PI * (3 - sqrt(5.0));
    for (int k = 0; k < n; k++) {
        double z = 1 - (k + 0.5) / n, r = sqrt(fmax(0, 1 - z * z)), ph = golden * k;
        double o[3] = {r * cos(ph), r * sin(ph), zs * z};
        put(c, gid, o);
    }
}

/* Rows of constant θo (from the back normal) every 4° from 2°, 0.5° apart along each,
 * and the back normal itself: the transmission scan. */
static void rows(cap *c, int gid)
{
    double o0[3] = {0, 0, -1};
    put(c, gid, o0);
    for (double t = 2; t < 86; t += 4) {
        int n = (int)ceil(360 * sin(t * DEG) / 0.5);
        for (int k = 0; k < n; k++) {
            double ph = 2 * M_PI * k / n;
            double o[3] = {sin(t * DEG) * cos(ph), sin(t * DEG) * sin(ph), -cos(t * DEG)};
            put(c, gid, o);
        }
    }
}

/* n directions of a Fibonacci disk of radius rad about the unit centre ctr. */
static void patch(cap *c, int gid, const double ctr[3], double rad, int n)
{
    double e1[3] = {ctr[2], 0, -ctr[0]}, e2[3] = {0, 1, 0}; /* ctr has y = 0 */
    double l = sqrt(dot3(e1, e1));
    for (int k = 0; k < 3; k++)
        e1[k] /= l;
    const double golden = M_PI * (3 - sqrt(5.0));
    for (int k = 0; k < n; k++) {
        double r = rad * sqrt((k + 0.5) / n), ph = golden * k, o[3];
        for (int q = 0; q < 3; q++)
            o[q] = cos(r) * ctr[q] + sin(r) * (cos(ph) * e1[q] + sin(ph) * e2[q]);
        put(c, gid, o);
    }
}

int main(void)
{
    gn_walter_params p = {
        GN_MODEL_WALTER, 0.02, 0.9, 0.04, 0.08, 0, 0, 0.85, 0.04, 0.15, 1, 1.5, 0};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    gn_fit_data d;
    gn_fit_data_init(&d);
    const double th[] = {0, 15, 30, 45, 60, 75};
    cap c = {&d, &p, {0}, {7}, 0};
    for (int k = 0; k < 6; k++) {
        double t = th[k] * DEG, st = sin(t) / 1.5;
        double i[3] = {sin(t), 0, cos(t)}, mir[3] = {-sin(t), 0, cos(t)};
        /* the patch's centre: 3.3° further from the normal than the refracted peak */
        double tp = asin(st) + 3.3 * DEG, pc[3] = {-sin(tp), 0, -cos(tp)};
        memcpy(c.i, i, sizeof i);
        int gr, gt;
        CHECK(gn_fit_data_group(&d, th[k], 0, 'r', &gr, &e) == 0);
        CHECK(gn_fit_data_group(&d, th[k], 0, 't', &gt, &e) == 0);
        grid(&c, gr, 1, 4000);
        patch(&c, gr, mir, 8 * DEG, 1500);
        rows(&c, gt);
        patch(&c, gt, pc, 1.5 * DEG, 100);
    }
    CHECK(c.fails == 0);
    CHECK(gn_fit_data_weights(&d, 0, &e) == 0);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    gn_interp *ip = NULL;
    gn_interp_stats st;
    CHECK_MSG(gn_interp_build(&d, &o, &ip, &st, &e) == 0, "%s", e.msg);
    if (!ip)
        return check_done("test_interp_peakpatch");
    for (int k = 0; k < st.nnotes; k++)
        fprintf(stderr, "note: %s\n", st.notes[k]);
    for (int k = 0; k < 6; k++) {
        double t = th[k] * DEG, s = sin(t) / 1.5;
        double i[3] = {sin(t), 0, cos(t)}, tr[3] = {-s, 0, -sqrt(1 - s * s)};
        double R, T, R0, T0;
        gn_interp_albedo(ip, i, &R, &T);
        CHECK(gn_walter_albedo(&m, i, 64, &R0, &T0) == 0);
        double f = gn_interp_eval(ip, i, tr), f0 = ref_f(&p, i, tr);
        fprintf(stderr, "θi %2.0f: R %.4f (model %.4f)  T %.4f (model %.4f)  f(peak) %.2f (%.2f)\n",
                th[k], R, R0, T, T0, f, f0);
        CHECK_NEAR(T, T0, 0.05, 0);
        /* at 75° the mirror peak reaches past the scan's 85°: R is +10 % there, with or
         * without the hole fill (reflection is not what this test is about) */
        CHECK_NEAR(R, R0, th[k] < 70 ? 0.06 : 0.12, 0);
        CHECK_NEAR(f, f0, 0.3, 0);
    }
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_interp_peakpatch");
}
