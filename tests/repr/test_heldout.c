/* test_heldout.c — the error figures every representation is scored with (post/heldout.c):
 * the truth-list reader (values and file:line errors), rel-RMS and log-RMS of sources
 * whose errors are known by construction (a scaled truth gives rel-RMS = the scale − 1
 * exactly; log-RMS by the formula evaluated here), the reversed argument order on a
 * deliberately non-reciprocal source, and the quadrature albedo against a constant (exact)
 * and against bsdf/'s independent visible-normal quadrature (gn_walter_albedo). */
#include "check.h"
#include "post.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* A source returning scale × the truth model f(i, o) = 0.1 + 0.05·(iz + 2·oz) (not
 * reciprocal: f(o, i) = 0.1 + 0.05·(oz + 2·iz)). */
typedef struct scaled {
    double scale;
} scaled;

static double model(const double i[3], const double o[3])
{
    return 0.1 + 0.05 * (fabs(i[2]) + 2 * fabs(o[2]));
}

static double scaled_eval(void *ctx, const double i[3], const double o[3])
{
    return ((scaled *)ctx)->scale * model(i, o);
}

static double const_eval(void *ctx, const double i[3], const double o[3])
{
    (void)i, (void)o;
    return *(double *)ctx;
}

static void truth_file(void)
{
    char path[] = "/tmp/gn_heldout_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    FILE *f = fdopen(fd, "w");
    /* three points: two reflection, one transmission, with the model's exact values */
    double pts[3][4] = {{10, 0, 30, 180}, {40, 90, 60, 200}, {20, 0, 150, 10}};
    fprintf(f, "# theta_i phi_i theta_o phi_o bsdf\n\n");
    for (int k = 0; k < 3; k++) {
        double i[3], o[3];
        gn_dir_from_pab(pts[k][0], pts[k][1], i);
        gn_dir_from_pab(pts[k][2], pts[k][3], o);
        fprintf(f, "%g %g %g %g %.17g\n", pts[k][0], pts[k][1], pts[k][2], pts[k][3], model(i, o));
    }
    fclose(f);
    gn_err e;
    gn_err_clear(&e);
    gn_truth t;
    CHECK(gn_truth_load(path, &t, &e) == 0);
    CHECK(t.n == 3);

    /* scale 1.1: every point off by 10 %: rel-RMS 0.1 exactly; log-RMS by its formula */
    scaled sc = {1.1};
    gn_bsdf_src src = {.ctx = &sc, .eval = scaled_eval};
    gn_herr2 h;
    gn_truth_errors(&t, &src, 'r', 1, &h);
    CHECK(h.fwd.n == 2);
    CHECK_NEAR(h.fwd.rel_rms, 0.1, 1e-12, 0);
    double sl = 0, se = 0, ss = 0;
    for (int k = 0; k < 2; k++) {
        double i[3], o[3];
        gn_dir_from_pab(t.v[5 * k], t.v[5 * k + 1], i);
        gn_dir_from_pab(t.v[5 * k + 2], t.v[5 * k + 3], o);
        double y = t.v[5 * k + 4];
        double l = log((1.1 * y + 1e-3) / (y + 1e-3));
        sl += l * l;
        double r = 1.1 * model(o, i) - y; /* the reversed query */
        se += r * r;
        ss += y * y;
    }
    CHECK_NEAR(h.fwd.log_rms, sqrt(sl / 2), 1e-12, 0);
    CHECK_NEAR(h.rev.rel_rms, sqrt(se / ss), 1e-12, 0);
    CHECK(h.recip_gap > 0.05); /* the model is not reciprocal */
    gn_truth_errors(&t, &src, 't', 0, &h);
    CHECK(h.fwd.n == 1);
    CHECK_NEAR(h.fwd.rel_rms, 0.1, 1e-12, 0);
    CHECK(h.rev.rel_rms == h.fwd.rel_rms && h.recip_gap == 0);
    gn_truth_errors(&t, &src, 0, 0, &h);
    CHECK(h.fwd.n == 3);
    gn_truth_free(&t);

    /* a bad line names file:line */
    f = fopen(path, "a");
    fprintf(f, "1 2 3 oops 5\n");
    fclose(f);
    CHECK(gn_truth_load(path, &t, &e) == GN_EFORMAT);
    char want[4200];
    snprintf(want, sizeof want, "%s:6:", path);
    CHECK_MSG(strstr(e.msg, want) != NULL, "%s", e.msg);
    unlink(path);
    CHECK(gn_truth_load(path, &t, &e) == GN_EIO);
}

static void albedo(void)
{
    /* a constant BSDF c: ∫ c cos dω = πc on each side, exactly under the midpoint rule */
    double c = 0.2;
    gn_bsdf_src k = {.ctx = &c, .eval = const_eval};
    double i[3], R, T;
    gn_dir_from_pab(35, 0, i);
    gn_src_albedo(&k, i, 64, &R, &T);
    CHECK_NEAR(R, M_PI * c, 1e-12, 0);
    CHECK_NEAR(T, M_PI * c, 1e-12, 0);

    /* a rough Walter model against bsdf/'s visible-normal quadrature */
    gn_walter_params p = {GN_MODEL_WALTER, 0.1, 0.8, 0.04, 0.3, 0.3, 0.3, 0.6, 0.04, 0.35, 1, 1.5, 0};
    gn_walter m;
    gn_err e;
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    gn_bsdf_src ws;
    gn_walter_src(&m, &ws);
    for (double th = 0; th <= 70; th += 35) {
        gn_dir_from_pab(th, 0, i);
        double Rr, Tr;
        gn_walter_albedo(&m, i, 0, &Rr, &Tr);
        gn_src_albedo(&ws, i, 512, &R, &T);
        CHECK_NEAR(R, Rr, 2e-3, 0);
        CHECK_NEAR(T, Tr, 5e-3, 0);
    }
}

int main(void)
{
    truth_file();
    albedo();
    return check_done("test_heldout");
}
