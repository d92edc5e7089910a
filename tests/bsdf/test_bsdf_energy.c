/* test_bsdf_energy.c — directional albedo: Lambert columns exact; the quadrature's
 * convergence (n = 32, 64 against n = 256); agreement with an independent brute-force
 * integral over o of the basis columns themselves (checks the change of variables, the
 * refraction Jacobian and the radiance convention); the closed forms of the α → 0 limit
 * (α = 1e-5; mirror: F(θi), refraction: 1 − F with Snell, total internal reflection
 * from the back; at α = 1e-4 the lobe clipped by the critical angle still differs by 8e-6);
 * and energy R + T ≤ 1 for kd = 0 with one microsurface (α_r = α_t, f0r = f0t). */
#include "bsdf.h"
#include "bsdf_tu.h"
#include "check.h"

static double s5(double c)
{
    return pow(1 - c, 5);
}

/* ∫ col_k |oz| dω over the hemisphere of sign zs: Gauss in μ = |oz| (on [0, split] and
 * [split, 1]) × trapezoid in φ. The refraction lobe is discontinuous in o where its
 * microfacet normal reaches the horizon (D(h) > 0 at θh = 90°, none below): u_z = 0, a
 * circle μ = iz/η (light from the front) or η|iz| (from the back), hence the split. */
static void brute(const gn_walter_nl *nl, const double i[3], double zs, double split,
                  double out[GN_WALTER_NCOL])
{
    enum { NM = 200, NP = 800 };
    static double x[NM], w[NM];
    static int init;
    if (!init) { /* Gauss–Legendre on [0,1] by Newton, independent of the library */
        tu_gauss01(NM, x, w);
        init = 1;
    }
    for (int k = 0; k < GN_WALTER_NCOL; k++)
        out[k] = 0;
    if (!(split > 0 && split < 1))
        split = 0.5;
    for (int piece = 0; piece < 2; piece++) {
        double lo = piece ? split : 0, len = piece ? 1 - split : split;
        for (int a = 0; a < NM; a++) {
            double mu = lo + len * x[a], st = sqrt(1 - mu * mu);
            for (int b = 0; b < NP; b++) {
                double ph = 2 * M_PI * (b + 0.5) / NP;
                double o[3] = { st * cos(ph), st * sin(ph), zs * mu }, col[GN_WALTER_NCOL];
                gn_walter_basis(nl, i, o, col);
                for (int k = 0; k < GN_WALTER_NCOL; k++)
                    out[k] += len * w[a] * (2 * M_PI / NP) * mu * col[k];
            }
        }
    }
}

static gn_walter_nl mk(gn_tlobe t, double ar, double ar2, double at, double eta)
{
    gn_walter_nl nl = { .tlobe = t, .alpha_rx = ar, .alpha_ry = ar2, .alpha_t = at, .eta = eta };
    return nl;
}

int main(void)
{
    double i[3], R[GN_WALTER_NCOL], T[GN_WALTER_NCOL];

    /* A. Lambert exact */
    gn_walter_params lp = { .model = GN_MODEL_WALTER, .kd = 0.37, .alpha_r = 0.2, .alpha_t = 0.2,
                            .eta_i = 1, .eta_o = 1.5, .kdt = 0.21 };
    gn_walter lm;
    CHECK(gn_walter_init(&lm, &lp, NULL) == 0);
    for (double th = 0; th < 90; th += 17) {
        double r, t;
        gn_dir_from_pab(th, 10, i);
        CHECK(gn_walter_albedo(&lm, i, 0, &r, &t) == 0);
        CHECK(r == 0.37 && t == 0.21);
        gn_walter_albedo_basis(&lm.nl, i, 0, R, T);
        CHECK(R[GN_COL_KD] == 1 && T[GN_COL_KDT] == 1 && T[GN_COL_KD] == 0 && R[GN_COL_KDT] == 0);
    }
    double bb[GN_WALTER_NCOL];
    gn_dir_from_pab(30, 0, i);
    brute(&lm.nl, i, 1, 0.5, bb);
    CHECK_NEAR(bb[GN_COL_KD], 1, 1e-12, 0); /* the brute-force integrator itself */

    /* B. convergence against n = 256 */
    static const double al[] = { 1e-4, 1e-2, 0.3, 1 };
    static const double th4[] = { 0, 45, 80, 89.9 };
    double worst32 = 0, worst64 = 0;
    for (int tl = 0; tl < 3; tl++)
        for (int a = 0; a < 4; a++)
            for (int t = 0; t < 4; t++)
                for (int side = 0; side < 2; side++) {
                    gn_walter_nl nl = tl == 0 ? mk(GN_TLOBE_WALTER, al[a], al[a], al[a], 1.5)
                                      : tl == 1 ? mk(GN_TLOBE_THIN, al[a], al[a], al[a], 1.5)
                                                : mk(GN_TLOBE_NONE, al[a], fmin(1, 3 * al[a]), 1, 1.5);
                    gn_dir_from_pab(side ? 180 - th4[t] : th4[t], 40, i);
                    double Rr[GN_WALTER_NCOL], Tr[GN_WALTER_NCOL];
                    CHECK(gn_walter_albedo_basis(&nl, i, 256, Rr, Tr) == 0);
                    for (int n = 32; n <= 64; n *= 2) {
                        CHECK(gn_walter_albedo_basis(&nl, i, n, R, T) == 0);
                        double e = 0;
                        for (int k = 0; k < GN_WALTER_NCOL; k++)
                            e = fmax(e, fmax(fabs(R[k] - Rr[k]), fabs(T[k] - Tr[k])));
                        if (n == 32)
                            worst32 = fmax(worst32, e);
                        else
                            worst64 = fmax(worst64, e);
                    }
                }
    printf("albedo quadrature |error| vs n=256 (alpha 1e-4..1, theta_i 0..89.9, both sides): "
           "n=32 %.2e, n=64 %.2e\n", worst32, worst64);
    CHECK(worst32 < 1e-4);
    CHECK(worst64 < 1e-6);

    /* C. against brute force over o (wide lobes, where the o-grid resolves them) */
    double worstb = 0;
    static const double alb[] = { 0.1, 0.3, 1 };
    static const double thb[] = { 0, 40, 70 };
    for (int tl = 0; tl < 3; tl++)
        for (int a = 0; a < 3; a++)
            for (int t = 0; t < 3; t++)
                for (int side = 0; side < 2; side++) {
                    gn_walter_nl nl = tl == 0 ? mk(GN_TLOBE_WALTER, alb[a], alb[a], alb[a], 1.5)
                                      : tl == 1 ? mk(GN_TLOBE_THIN, alb[a], alb[a], alb[a], 1.5)
                                                : mk(GN_TLOBE_NONE, alb[a], 2 * alb[a], 1, 1.5);
                    gn_dir_from_pab(side ? 180 - thb[t] : thb[t], 25, i);
                    double bR[GN_WALTER_NCOL], bT[GN_WALTER_NCOL];
                    double split = side ? 1.5 * fabs(i[2]) : i[2] / 1.5;
                    brute(&nl, i, side ? -1 : 1, 0.5, bR);
                    brute(&nl, i, side ? 1 : -1, split, bT);
                    gn_walter_albedo_basis(&nl, i, 64, R, T);
                    for (int k = 0; k < GN_WALTER_NCOL; k++) {
                        double e = fmax(fabs(R[k] - bR[k]), fabs(T[k] - bT[k]));
                        worstb = fmax(worstb, e);
                        CHECK_MSG(e < 1e-6, "tl %d a %g th %g side %d col %d: quad R %.9f T %.9f "
                                  "brute R %.9f T %.9f", tl, alb[a], thb[t], side, k, R[k], T[k],
                                  bR[k], bT[k]);
                    }
                }
    printf("albedo quadrature vs brute force over o (alpha 0.1..1): max |diff| %.2e\n", worstb);

    /* D. α → 0 closed forms (α = 1e-5) */
    double worstd = 0;
    for (double th = 0; th <= 70; th += 10) {
        double c = cos(th * M_PI / 180), s = sin(th * M_PI / 180);
        gn_walter_nl w = mk(GN_TLOBE_WALTER, 1e-5, 1e-5, 1e-5, 1.5);
        gn_dir_from_pab(th, 0, i);
        gn_walter_albedo_basis(&w, i, 0, R, T);
        double ex[3] = { 1, s5(c), 1 - s5(c) };
        double got[3] = { R[GN_COL_RA], R[GN_COL_RB], T[GN_COL_T] };
        for (int k = 0; k < 3; k++) {
            CHECK_NEAR(got[k], ex[k], 0, 1e-6);
            worstd = fmax(worstd, fabs(got[k] - ex[k]));
        }
        /* from the back: Snell into air, Schlick at the air-side cosine; TIR beyond 41.8° */
        gn_dir_from_pab(180 - th, 0, i);
        gn_walter_albedo_basis(&w, i, 0, R, T);
        double sa = 1.5 * s, exb = sa < 1 ? 1 - s5(sqrt(1 - sa * sa)) : 0;
        CHECK_NEAR(T[GN_COL_T], exb, 0, 1e-6);
        worstd = fmax(worstd, fabs(T[GN_COL_T] - exb));
        gn_walter_nl tn = mk(GN_TLOBE_THIN, 1e-5, 1e-5, 1e-5, 1.5);
        gn_walter_albedo_basis(&tn, i, 0, R, T);
        CHECK_NEAR(T[GN_COL_T], 1 - s5(c), 0, 1e-6);
        worstd = fmax(worstd, fabs(T[GN_COL_T] - (1 - s5(c))));
    }
    printf("alpha = 1e-5 against the specular closed forms: max |diff| %.2e\n", worstd);

    /* E. energy: R + T <= 1 for kd = kdt = 0, ksr = kst = 1, f0r = f0t, α_r = α_t */
    static const double ths[] = { 0, 10, 20, 30, 40, 50, 60, 70, 80, 85, 89, 89.9 };
    static const double ale[] = { 1e-4, 1e-3, 1e-2, 0.1, 0.3, 1 };
    static const double etas[] = { 1 + 1e-4, 1.01, 1.5, 3 };
    static const double f0s[] = { 0, 0.04, 0.5, 1 };
    double maxsum = 0, maxsum_mixed = 0;
    int nsum = 0;
    for (int tl = 0; tl < 2; tl++)
        for (size_t a = 0; a < 6; a++)
            for (size_t e = 0; e < (tl ? 1 : 4); e++)
                for (size_t t = 0; t < 12; t++)
                    for (int side = 0; side < 2; side++) {
                        gn_walter_nl nl = mk(tl ? GN_TLOBE_THIN : GN_TLOBE_WALTER, ale[a], ale[a],
                                             ale[a], etas[e]);
                        gn_dir_from_pab(side ? 180 - ths[t] : ths[t], 0, i);
                        CHECK(gn_walter_albedo_basis(&nl, i, 48, R, T) == 0);
                        for (int f = 0; f < 4; f++) {
                            double f0 = f0s[f];
                            double sum = f0 * R[GN_COL_RA] + (1 - f0) * R[GN_COL_RB] +
                                         (1 - f0) * T[GN_COL_T];
                            nsum++;
                            maxsum = fmax(maxsum, sum);
                            CHECK_MSG(sum <= 1 + 1e-6, "R+T = %.9f: tl %d a %g eta %g th %g side %d f0 %g",
                                      sum, tl, ale[a], etas[e], ths[t], side, f0);
                        }
                        /* two different microsurfaces: not bounded by physics, reported */
                        nl.alpha_rx = nl.alpha_ry = ale[(a + 3) % 6];
                        CHECK(gn_walter_albedo_basis(&nl, i, 48, R, T) == 0);
                        maxsum_mixed = fmax(maxsum_mixed, 0.04 * R[GN_COL_RA] + 0.96 * R[GN_COL_RB] +
                                                              0.96 * T[GN_COL_T]);
                    }
    printf("R+T (kd=0, ksr=kst=1, f0r=f0t, alpha_r=alpha_t): max %.9f over %d cases; "
           "with alpha_r != alpha_t (not a single microsurface): max %.6f\n",
           maxsum, nsum, maxsum_mixed);

    /* CAL is not supported by the quadrature */
    gn_walter_nl cal = mk(GN_TLOBE_CAL, 0.1, 0.1, 0.1, 1.5);
    CHECK(gn_walter_albedo_basis(&cal, i, 0, R, T) == GN_EINVAL);
    return check_done("test_bsdf_energy");
}
