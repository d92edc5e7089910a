/* test_bsdf_ref.c — the double-precision stable forms against an independent reference:
 * the naive textbook formulas (tan²θ, cos⁴θ, Walter 2007 eq. 21 with η_i, η_o and
 * (η_i i·h + η_o o·h)², G1 = 2/(1 + √(1 + α²tan²θ)) with χ⁺, 1/(4|iz||oz|)) evaluated
 * in long double, on α ∈ {1e-4 … 1}, cos θ down to 1e-12, η down to 1 + 1e-4, near the
 * peaks and far in the tails, with and without a diffuse floor (peak/floor > 1e7).
 * Both get the same double vectors. Tolerance: relative 1e-11 (measured ≤ 3.1e-12, at
 * α_t = 1e-4 with η = 1 + 1e-4, a 1e-8 rad lobe where the reference's own rounding of
 * η_o·o in long double is of that order; elsewhere ≤ 1e-13). */
#include "bsdf.h"
#include "bsdf_ref.h"
#include "bsdf_tu.h"
#include "check.h"

#include <stdint.h>

/* ---- test directions ---- */

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;

static double urand(void)
{
    return tu_xorshift(&rng_state);
}

/* Unit vector with cos θ = c (sign gives the side) and azimuth phi, rounded to double. */
static void dir_cos(ld c, ld phi, double v[3])
{
    ld s = sqrtl(1 - c * c);
    v[0] = (double)(s * cosl(phi));
    v[1] = (double)(s * sinl(phi));
    v[2] = (double)c;
}

/* Direction at polar angle th (radians, from +z; > π/2 on the back) and azimuth phi. */
static void dir_ang(ld th, ld phi, double v[3])
{
    v[0] = (double)(sinl(th) * cosl(phi));
    v[1] = (double)(sinl(th) * sinl(phi));
    v[2] = (double)cosl(th);
}

typedef struct {
    double worst;      /* max relative error / tolerance */
    double worst_rel;  /* max relative error */
    double worst_wide; /* the same for lobes wider than 1e-4 rad */
    double max_ratio;  /* largest value / diffuse floor seen */
    long n, nzero_mismatch;
} stats;

static void compare(const gn_walter_params *p, const gn_walter *m, const double i[3],
                    const double o[3], double w, stats *st, const char *what)
{
    double f = gn_walter_value(m, i, o);
    ld r = ref_f(p, i, o);
    st->n++;
    double floor = (p->kd + p->kdt) / M_PI;
    if (floor > 0 && f / floor > st->max_ratio)
        st->max_ratio = f / floor;
    double tol = 1e-11;
    if (r == 0) {
        if (f != 0) {
            st->nzero_mismatch++;
            CHECK_MSG(fabs(f) < 1e-12, "%s: ref 0, lib %.17g", what, f);
        }
        return;
    }
    double e = (double)(fabsl((ld)f - r) / fabsl(r));
    if (e > st->worst_rel)
        st->worst_rel = e;
    if (w >= 1e-4 && e > st->worst_wide)
        st->worst_wide = e;
    if (e / tol > st->worst)
        st->worst = e / tol;
    CHECK_MSG(e <= tol, "%s: model %s a_r %g a_t %g eta %.17g i (%.17g %.17g %.17g) o (%.17g "
              "%.17g %.17g): lib %.17g ref %.17Lg rel %.3g tol %.3g",
              what, gn_model_name(p->model), p->alpha_r, p->alpha_t, p->eta_o, i[0], i[1], i[2],
              o[0], o[1], o[2], f, r, e, tol);
}

/* All direction families for one parameter set. */
static void run_set(const gn_walter_params *p, stats *st)
{
    gn_walter m;
    gn_err err;
    gn_err_clear(&err);
    CHECK_MSG(gn_walter_init(&m, p, &err) == 0, "%s", err.msg);
    double ar = p->model == GN_MODEL_ANISO ? fmin(p->alpha_rx, p->alpha_ry) : p->alpha_r;
    double eta = p->eta_o / p->eta_i;
    double wt = p->alpha_t * fmin(1.0, fabs(eta - 1.0));
    double i[3], o[3];
    /* random pairs over the whole sphere */
    for (int k = 0; k < 400; k++) {
        dir_cos(2 * urand() - 1, 2 * M_PI * urand(), i);
        dir_cos(2 * urand() - 1, 2 * M_PI * urand(), o);
        compare(p, &m, i, o, fmin(ar, wt), st, "random");
    }
    static const double thetas[] = { 0, 10, 30, 60, 80, 89, 89.9 };
    static const double offs[] = { 0, 0.3, -0.3, 1, -1, 3, -3, 10 };
    for (size_t a = 0; a < sizeof thetas / sizeof thetas[0]; a++) {
        ld ti = thetas[a] * PI_L / 180, pi = 0.7L;
        for (int side = 0; side < 2; side++) {
            ld tis = side ? PI_L - ti : ti; /* light from the back */
            dir_ang(tis, pi, i);
            for (size_t b = 0; b < sizeof offs / sizeof offs[0]; b++)
                for (size_t c = 0; c < sizeof offs / sizeof offs[0]; c++) {
                    /* around the mirror direction */
                    ld d1 = offs[b] * ar, d2 = offs[c] * ar;
                    ld tr = tis + d1;
                    dir_ang(tr, pi + PI_L + d2, o);
                    if ((double)o[2] * i[2] > 0)
                        compare(p, &m, i, o, ar, st, "near mirror");
                    /* around the refracted (or, thin sheet, straight-through) direction */
                    ld st_i = sinl(ti), s_t;
                    if (p->model == GN_MODEL_THIN)
                        s_t = st_i;
                    else
                        s_t = side ? st_i * eta : st_i / eta;
                    if (s_t < 1) {
                        ld tt = asinl(s_t);
                        ld e1 = offs[b] * wt, e2 = offs[c] * wt;
                        ld to = side ? tt + e1 : PI_L - tt + e1;
                        dir_ang(to, pi + PI_L + e2, o);
                        if ((double)o[2] * i[2] < 0)
                            compare(p, &m, i, o, wt, st, "near refraction");
                    }
                }
        }
    }
    /* grazing: cos θ down to 1e-12 on either or both directions */
    static const double cs[] = { 1e-12, 1e-9, 1e-6, 1e-3, 0.1 };
    for (size_t a = 0; a < 5; a++)
        for (size_t b = 0; b < 5; b++)
            for (int sgn = -1; sgn <= 1; sgn += 2)
                for (int az = 0; az < 4; az++) {
                    dir_cos(cs[a], 0.3, i);
                    dir_cos(sgn * cs[b], 0.3 + az * PI_L / 2 + (az == 2 ? 0 : 1e-3L), o);
                    compare(p, &m, i, o, fmin(ar, wt), st, "grazing");
                    dir_cos(-cs[a], 0.3, i); /* and from the back */
                    compare(p, &m, i, o, fmin(ar, wt), st, "grazing back");
                }
}

int main(void)
{
    static const double alphas[] = { 1e-4, 1e-3, 1e-2, 0.1, 1 };
    static const double etas[] = { 1 + 1e-4, 1.001, 1.1, 1.5, 2.5, 1 / 1.5 };
    stats st = { 0 };
    for (int floor = 0; floor < 2; floor++)
        for (size_t a = 0; a < 5; a++)
            for (size_t e = 0; e < 6; e++) {
                gn_walter_params p = { .model = GN_MODEL_WALTER, .kd = floor ? 1e-3 : 0,
                                       .ksr = 0.9, .f0r = 0.04, .alpha_r = alphas[a],
                                       .kst = 0.85, .f0t = 0.04, .alpha_t = alphas[(a + e) % 5],
                                       .eta_i = 1, .eta_o = etas[e], .kdt = floor ? 1e-3 : 0 };
                run_set(&p, &st);
                p.model = GN_MODEL_THIN;
                p.alpha_t = alphas[a];
                run_set(&p, &st);
                if (e < 3) {
                    p.model = GN_MODEL_ANISO;
                    p.alpha_rx = alphas[a];
                    p.alpha_ry = alphas[(a + 1 + e) % 5];
                    run_set(&p, &st);
                }
            }
    printf("ref: %ld comparisons, max rel err %.3g (lobes wider than 1e-4 rad: %.3g), "
           "max err/tol %.3g, ref-0/lib-nonzero %ld, max peak/diffuse floor %.3g\n",
           st.n, st.worst_rel, st.worst_wide, st.worst, st.nzero_mismatch, st.max_ratio);
    CHECK(st.max_ratio > 1e7);
    return check_done("test_bsdf_ref");
}
