/* test_albedo_many.c — gn_src_albedo_many (post/albedo_many.c): jobs for three sources (a
 * pure Lambertian, where the midpoint rule is exact: R = kd; a Walter model against its
 * closed-form albedo gn_walter_albedo, an independent quadrature; a constant transmitter)
 * at seven incidences, on 1, 2 and 3 threads; every job's R and T are those of its own
 * gn_src_albedo call, whatever the thread count. */
#include "check.h"
#include "post.h"

#include <math.h>
#include <stdio.h>

enum { NI = 7, NS = 3, NJ = NI * NS, QUAD = 128 };

int main(void)
{
    gn_walter_params lam = {.model = GN_MODEL_WALTER,
                            .kd = 0.3,
                            .alpha_r = 0.2,
                            .alpha_rx = 0.2,
                            .alpha_ry = 0.2,
                            .alpha_t = 0.2,
                            .eta_i = 1,
                            .eta_o = 1.5};
    gn_walter_params wal = {
        GN_MODEL_WALTER, 0.02, 0.9, 0.04, 0.3, 0.3, 0.3, 0.85, 0.04, 0.4, 1.0, 1.5, 0.0};
    gn_walter_params tr = lam;
    tr.kd = 0;
    tr.kdt = 0.25;
    gn_walter m[NS];
    gn_bsdf_src s[NS];
    gn_err e = {0};
    const gn_walter_params *p[NS] = {&lam, &wal, &tr};
    for (int k = 0; k < NS; k++) {
        CHECK_MSG(gn_walter_init(&m[k], p[k], &e) == 0, "%s", e.msg);
        gn_walter_src(&m[k], &s[k]);
    }
    const gn_bsdf_src *srcs[NJ];
    double dirs[NJ][3];
    for (int j = 0; j < NJ; j++) {
        double th = (j % NI) * 12.5 * M_PI / 180; /* 0 … 75° */
        dirs[j][0] = sin(th);
        dirs[j][1] = 0;
        dirs[j][2] = cos(th);
        srcs[j] = &s[j / NI];
    }
    for (int nt = 1; nt <= 3; nt++) {
        double R[NJ], T[NJ];
        gn_src_albedo_many(NJ, srcs, (const double(*)[3])dirs, QUAD, nt, R, T);
        for (int j = 0; j < NJ; j++) {
            double r1, t1;
            gn_src_albedo(srcs[j], dirs[j], QUAD, &r1, &t1);
            CHECK_MSG(R[j] == r1 && T[j] == t1, "%d threads, job %d: %.17g %.17g vs %.17g %.17g",
                      nt, j, R[j], T[j], r1, t1);
        }
        for (int k = 0; k < NI; k++) {
            CHECK_MSG(fabs(R[k] - 0.3) < 1e-12 && fabs(T[k]) < 1e-15,
                      "Lambertian: R %.15g T %g at job %d", R[k], T[k], k);
            double rw, tw;
            CHECK(gn_walter_albedo(&m[1], dirs[NI + k], 64, &rw, &tw) == 0);
            CHECK_MSG(fabs(R[NI + k] - rw) < 0.01 * rw && fabs(T[NI + k] - tw) < 0.01 * tw,
                      "Walter at job %d: R %g (closed form %g) T %g (%g)", NI + k, R[NI + k], rw,
                      T[NI + k], tw);
            CHECK_MSG(fabs(T[2 * NI + k] - 0.25) < 1e-12 && fabs(R[2 * NI + k]) < 1e-15,
                      "transmitter: T %.15g R %g", T[2 * NI + k], R[2 * NI + k]);
        }
    }
    return check_done("test_albedo_many");
}
