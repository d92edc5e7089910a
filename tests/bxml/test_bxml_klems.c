/* test_bxml_klems.c — Klems bases and the builder against independent references: the
 * patch tables (145/73/41 patches, band edges of RADIANCE's bsdf_m.c), Σ Λ = π per
 * hemisphere (closed form: the bands tile the hemisphere), the patch of each centre is
 * itself, hand-placed directions land in hand-counted patches; a Lambertian source gives
 * exactly kd/π in every entry of every part; for the exact Walter model the Klems albedo
 * Σ_o m[o][i]·Λ_o matches gn_walter_albedo (deterministic quadrature) averaged over the
 * incident patch; a Klems matrix written to XML, read back, used as a source (through
 * gn_bxml_eval, RADIANCE's query) and tabulated again gives the same matrix. */
#include "bsdf.h"
#include "check.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static double pol(double th_deg, double ph_deg, double v[3])
{
    double t = th_deg * M_PI / 180, p = ph_deg * M_PI / 180;
    v[0] = sin(t) * cos(p);
    v[1] = sin(t) * sin(p);
    v[2] = cos(t);
    return 0;
}

static void test_tables(void)
{
    gn_klems_basis b;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_klems_basis_named("LBNL/Klems Full", &b, &e) == 0);
    CHECK(b.n == 145 && b.nbands == 9);
    const double full_lo[9] = {0, 5, 15, 25, 35, 45, 55, 65, 75};
    const int full_np[9] = {1, 8, 16, 20, 24, 24, 24, 16, 12};
    for (int j = 0; j < 9; j++) {
        CHECK(b.theta_lo[j] == full_lo[j] && b.nphi[j] == full_np[j]);
        CHECK(b.theta_hi[j] == (j < 8 ? full_lo[j + 1] : 90));
    }
    CHECK(gn_klems_basis_named("lbnl/klems half", &b, &e) == 0);
    CHECK(b.n == 73 && b.nbands == 7 && b.theta_lo[1] == 6.5 && b.theta_lo[6] == 76.5 &&
          b.nphi[4] == 20);
    CHECK(gn_klems_basis_named("LBNL/Klems Quarter", &b, &e) == 0);
    CHECK(b.n == 41 && b.nbands == 5 && b.theta_lo[2] == 27 && b.theta_lo[4] == 66 &&
          b.nphi[2] == 12);
    CHECK(gn_klems_basis_named("LBNL/Klems Eighth", &b, &e) == GN_ENOTFOUND);
    CHECK(strstr(e.msg, "Eighth") != NULL);

    const char *names[3] = {"LBNL/Klems Full", "LBNL/Klems Half", "LBNL/Klems Quarter"};
    for (int k = 0; k < 3; k++) {
        gn_klems_basis_named(names[k], &b, NULL);
        double sum = 0;
        int self = 0;
        for (int p = 0; p < b.n; p++) {
            sum += gn_klems_lambda(&b, p);
            double v[3];
            gn_klems_centre(&b, p, v);
            self += gn_klems_patch(&b, v) == p;
            v[2] = -v[2]; /* z sign ignored */
            self += gn_klems_patch(&b, v) == p;
        }
        CHECK_NEAR(sum, M_PI, 1e-13, 0);
        CHECK_MSG(self == 2 * b.n, "%s: %d of %d centres in their patch", names[k], self, 2 * b.n);
    }
    /* hand-placed directions in the Full basis */
    gn_klems_basis_named("LBNL/Klems Full", &b, NULL);
    double v[3];
    pol(0, 0, v);
    CHECK(gn_klems_patch(&b, v) == 0);
    pol(10, 0, v);
    CHECK(gn_klems_patch(&b, v) == 1);
    pol(10, 44, v); /* nearest centre 45° */
    CHECK(gn_klems_patch(&b, v) == 2);
    pol(10, 350, v); /* 350/45 = 7.8 → 8 → wraps to 0 */
    CHECK(gn_klems_patch(&b, v) == 1);
    pol(5.0000001, 0, v); /* the lower edge belongs to the band above */
    CHECK(gn_klems_patch(&b, v) == 1);
    pol(4.9999999, 0, v);
    CHECK(gn_klems_patch(&b, v) == 0);
    pol(89.9, 30, v); /* band 8 (12 patches from 133), 30° → 1 */
    CHECK(gn_klems_patch(&b, v) == 134);
    pol(50, 100, v); /* band 5 (24 from 1+8+16+20+24 = 69), 100/15 = 6.7 → 7 */
    CHECK(gn_klems_patch(&b, v) == 76);
    double h[3] = {1, 0, 0};
    CHECK(gn_klems_patch(&b, h) == -1);
    /* Λ of the cap: π sin²5° */
    CHECK_NEAR(gn_klems_lambda(&b, 0), M_PI * pow(sin(5 * M_PI / 180), 2), 1e-14, 0);
}

/* A constant source. */
static double const_eval(void *ctx, const double i[3], const double o[3])
{
    (void)i;
    (void)o;
    return *(const double *)ctx;
}

static void test_lambert(void)
{
    gn_klems_basis b;
    gn_klems_basis_named("LBNL/Klems Full", &b, NULL);
    double kd = 0.37, f = kd / M_PI;
    gn_bsdf_src src = {.ctx = &f, .eval = const_eval};
    gn_err e;
    gn_err_clear(&e);
    for (int p = 0; p < 4; p++) {
        gn_klems k;
        memset(&k, 0, sizeof k);
        CHECK(gn_klems_build(&k, (gn_part)p, &src, &b, 256, 2, &e) == 0);
        int exact = 0;
        for (int j = 0; j < b.n * b.n; j++)
            exact += k.m[j] == kd / M_PI;
        CHECK_MSG(exact == b.n * b.n, "part %d: %d of %d entries exactly kd/π", p, exact,
                  b.n * b.n);
        gn_klems_free(&k);
    }
}

/* The mean of gn_walter_albedo (quad² rule) over q × q points of incident patch i (uniform
 * in cos²θ and φ; front incident = (−x, −y, z)), independent of the builder's lattices. */
static void patch_albedo(const gn_walter *m, const gn_klems_basis *b, int i, int q, int quad,
                         double *R, double *T)
{
    int li = 0, kk = i;
    while (kk >= b->nphi[li])
        kk -= b->nphi[li++];
    double c0 = cos(b->theta_lo[li] * M_PI / 180), c1 = cos(b->theta_hi[li] * M_PI / 180);
    *R = *T = 0;
    for (int s = 0; s < q * q; s++) {
        double u = (s / q + 0.5) / q, w = (s % q + 0.5) / q;
        double d = (1 - u) * c0 * c0 + u * c1 * c1, az = 2 * M_PI * (kk + w - 0.5) / b->nphi[li];
        double iv[3] = {-cos(az) * sqrt(1 - d), -sin(az) * sqrt(1 - d), sqrt(d)}, r, t;
        gn_walter_albedo(m, iv, quad, &r, &t);
        *R += r / (q * q);
        *T += t / (q * q);
    }
}

/* Klems matrices (rf, tf) of the Walter model P at nsamples pairs a patch pair: the albedo
 * Σo m[o][i]·Λo of each incident patch in pats against patch_albedo (q × q points, quad²
 * rule), within tol_r (R) and tol_t (T) relative; prints the worst under what. */
static void klems_albedo(const char *what, const gn_walter_params *P, int nsamples, const int *pats,
                         int npat, int q, int quad, double tol_r, double tol_t)
{
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, P, &e) == 0);
    gn_bsdf_src src;
    gn_walter_src(&m, &src);
    gn_klems_basis b;
    gn_klems_basis_named("LBNL/Klems Full", &b, NULL);
    gn_klems kr, kt;
    memset(&kr, 0, sizeof kr);
    memset(&kt, 0, sizeof kt);
    CHECK(gn_klems_build(&kr, GN_PART_RF, &src, &b, nsamples, 0, &e) == 0);
    CHECK(gn_klems_build(&kt, GN_PART_TF, &src, &b, nsamples, 0, &e) == 0);
    double worst_r = 0, worst_t = 0;
    for (int k = 0; k < npat && kr.m && kt.m; k++) {
        int i = pats[k];
        double sr = 0, st = 0, rr, tt;
        for (int o = 0; o < b.n; o++) {
            sr += kr.m[o * b.n + i] * gn_klems_lambda(&b, o);
            st += kt.m[o * b.n + i] * gn_klems_lambda(&b, o);
        }
        patch_albedo(&m, &b, i, q, quad, &rr, &tt);
        double er = fabs(sr - rr) / rr, et = fabs(st - tt) / tt;
        worst_r = fmax(worst_r, er);
        worst_t = fmax(worst_t, et);
        CHECK_MSG(er < tol_r && et < tol_t, "%s: patch %d: R %g vs %g, T %g vs %g", what, i, sr, rr,
                  st, tt);
    }
    fprintf(stderr, "klems %s albedo: worst relative error R %.2e, T %.2e\n", what, worst_r,
            worst_t);
    gn_klems_free(&kr);
    gn_klems_free(&kt);
}

/* Walter reflection + transmission, rough lobes: Klems albedo vs the quadrature albedo
 * averaged over 4 × 4 points of the incident patch (the builder's 256 pairs are 1 × 16²
 * points), within 2 %. */
static void test_walter_albedo(void)
{
    gn_walter_params P = {.model = GN_MODEL_WALTER,
                          .kd = 0.1,
                          .ksr = 1,
                          .f0r = 0.04,
                          .alpha_r = 0.35,
                          .kst = 1,
                          .f0t = 0.04,
                          .alpha_t = 0.4,
                          .eta_i = 1,
                          .eta_o = 1.5,
                          .kdt = 0.05};
    const int pats[6] = {0, 3, 30, 70, 110, 130};
    klems_albedo("rough", &P, 256, pats, 6, 4, 64, 0.02, 0.02);
}

/* A narrow lobe (walter-iso's parameters: GGX α 0.08 in reflection, 0.15 in transmission)
 * at the default sampling: one patch of each band, its Klems albedo against the model's
 * quadrature albedo averaged over 8 × 8 points of the incident patch — within 3 % (R) and
 * 2 % (T) in each band (measured: 1.0 % and 0.4 %). With the incident and outgoing
 * lattices alike every incident point's mirror direction is an outgoing point and the peak
 * is read at its maximum (the old 4 × 4 points on both sides: the 75–90° band's R 0.700
 * against 0.282, +148 %; 8 × 8 points: +51 %); with 2 × 16 points it falls midway between
 * outgoing points every time (−7.4 %). Also gn_klems_strata's choices. */
static void test_narrow_albedo(void)
{
    gn_walter_params P = {.model = GN_MODEL_WALTER,
                          .kd = 0.02,
                          .ksr = 0.9,
                          .f0r = 0.04,
                          .alpha_r = 0.08,
                          .kst = 0.85,
                          .f0t = 0.04,
                          .alpha_t = 0.15,
                          .eta_i = 1,
                          .eta_o = 1.5};
    gn_klems_basis b;
    gn_klems_basis_named("LBNL/Klems Full", &b, NULL);
    int pats[GN_KLEMS_MAXBANDS], np = 0;
    for (int li = 0, first = 0; li < b.nbands; first += b.nphi[li++])
        pats[np++] = first + b.nphi[li] / 3; /* one patch of each band, off the φ = 0 plane */
    klems_albedo("narrow", &P, 0, pats, np, 8, 96, 0.03, 0.02);
    /* the strata: worked by hand from the rule (ri = N^¼/(2√2) rounded; ro nearest √N/ri with
     * the phases (ro·(2k + 1) − ri) mod 2ri distinct for k < ri) */
    const int want[][3] = {{1024, 2, 17}, {256, 1, 16}, {4096, 3, 22}, {16, 1, 4}, {1, 1, 1}};
    for (int q = 0; q < 5; q++) {
        int ri = 0, ro = 0;
        gn_klems_strata(want[q][0], &ri, &ro);
        CHECK_MSG(ri == want[q][1] && ro == want[q][2], "N %d: %d × %d", want[q][0], ri, ro);
    }
}

/* f(i, o) of a read file through RADIANCE's query: bsdfquery puts its second vector in the
 * incident slot, so the source value for light from i is gn_bxml_eval(x, o, i). */
static double bxml_src_eval(void *ctx, const double i[3], const double o[3])
{
    return gn_bxml_eval((const gn_bxml *)ctx, o, i);
}

static void test_import_export(void)
{
    gn_walter_params P = {.model = GN_MODEL_WALTER,
                          .kd = 0.2,
                          .ksr = 1,
                          .f0r = 0.04,
                          .alpha_r = 0.5,
                          .kst = 1,
                          .f0t = 0.04,
                          .alpha_t = 0.5,
                          .eta_i = 1,
                          .eta_o = 1.5,
                          .kdt = 0.1};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &P, &e) == 0);
    gn_bsdf_src src;
    gn_walter_src(&m, &src);
    gn_klems_basis b;
    gn_klems_basis_named("LBNL/Klems Full", &b, NULL);
    gn_bxml x;
    gn_bxml_init(&x, GN_BXML_KLEMS);
    snprintf(x.name, sizeof x.name, "walter test");
    x.thickness_mm = 3;
    for (int p = 0; p < 4; p++) {
        CHECK(gn_klems_build(&x.kl[p], (gn_part)p, &src, &b, 16, 0, &e) == 0);
        x.has[p] = 1;
    }
    char dir[] = "/tmp/gonio-bxml-klems-XXXXXX", path[256];
    CHECK(mkdtemp(dir) != NULL);
    snprintf(path, sizeof path, "%s/k.xml", dir);
    long long bytes = 0;
    CHECK(gn_bxml_write(&x, path, &bytes, &e) == 0);
    CHECK(bytes > 4 * 145 * 145 * 2);
    gn_bxml y;
    CHECK_MSG(gn_bxml_read(path, &y, &e) == 0, "%s", e.msg);
    CHECK(y.kind == GN_BXML_KLEMS && y.thickness_mm == 3 && strcmp(y.name, "walter test") == 0);
    /* read values are exactly the printed ones */
    int exact = 0, n = b.n * b.n;
    for (int p = 0; p < 4; p++)
        for (int j = 0; j < n; j++) {
            char buf[32];
            snprintf(buf, sizeof buf, "%.6g", x.kl[p].m[j]);
            exact += y.kl[p].m[j] == strtod(buf, NULL);
        }
    CHECK_MSG(exact == 4 * n, "%d of %d values read as printed", exact, 4 * n);
    /* the read file as a source, tabulated again: the same matrix (float storage and the
     * Lambertian split of the reader: 1e-6 relative) */
    gn_bsdf_src s2 = {.ctx = &y, .eval = bxml_src_eval};
    double worst = 0;
    for (int p = 0; p < 4; p++) {
        gn_klems k2;
        memset(&k2, 0, sizeof k2);
        CHECK(gn_klems_build(&k2, (gn_part)p, &s2, &b, 16, 0, &e) == 0);
        for (int j = 0; j < n; j++) {
            double d = fabs(k2.m[j] - y.kl[p].m[j]) / (y.kl[p].m[j] + 1e-6);
            if (d > worst)
                worst = d;
        }
        gn_klems_free(&k2);
    }
    CHECK_MSG(worst < 1e-6, "import → sample → export: worst relative change %g", worst);
    fprintf(stderr, "klems import/sample/export: worst relative change %.2e\n", worst);
    gn_bxml_free(&x);
    gn_bxml_free(&y);
    unlink(path);
    rmdir(dir);
}

int main(void)
{
    test_tables();
    test_lambert();
    test_walter_albedo();
    test_narrow_albedo();
    test_import_export();
    return check_done("test_bxml_klems");
}
