/* bench_albsweep.c — a file's hemispherical R(θi) and T(θi) against its source's on a fine
 * sweep of θi (φi 0), and where the transmission difference lies: the T integral split into
 * rings of angle from the straight-through direction −i (2, 5, 10, 20, 40, 180°).
 *   bench_albsweep FILE SOURCE [FROM TO STEP [N]]   (degrees; default 50 80 2, N 256)
 * FILE and SOURCE are anything gonio eval reads (XML, interpolant, FIT.json), each in its
 * own frame; the albedo is gn_src_albedo's N × N midpoint rule on the Shirley–Chiu square
 * (equal projected solid angle), the rings the same rule on the disk. It shows what a TT3
 * does to R(θi)/T(θi) between the measured incidences: a cell holds the mean over its
 * incident interval. */
#include "post.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define NRING 6
static const double ring_deg[NRING] = {2, 5, 10, 20, 40, 180};

/* T of src for light from i split into the rings around −i, by an n × n midpoint rule on
 * the unit disk (each cell 4/n² of projected solid angle). */
static void rings(const gn_bsdf_src *s, const double i[3], int n, double *t)
{
    for (int k = 0; k < NRING; k++)
        t[k] = 0;
    double w = 4.0 / ((double)n * n);
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            double u = (a + 0.5) / n * 2 - 1, v = (b + 0.5) / n * 2 - 1;
            if (u * u + v * v >= 1)
                continue;
            double o[3] = {u, v, -sqrt(1 - u * u - v * v)};
            double c = -(i[0] * o[0] + i[1] * o[1] + i[2] * o[2]);
            double d = acos(c > 1 ? 1 : c) * 180 / M_PI;
            int k = 0;
            while (k < NRING - 1 && d > ring_deg[k])
                k++;
            t[k] += s->eval(s->ctx, i, o) * w;
        }
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_albsweep FILE SOURCE [FROM TO STEP [N]]\n");
        return 2;
    }
    double from = argc > 3 ? atof(argv[3]) : 50, to = argc > 4 ? atof(argv[4]) : 80;
    double step = argc > 5 ? atof(argv[5]) : 2;
    int n = argc > 6 ? atoi(argv[6]) : 256;
    if (!(step > 0) || n < 16) {
        fprintf(stderr, "bench_albsweep: STEP > 0 and N >= 16\n");
        return 2;
    }
    gn_repr ra, rb;
    gn_err e = {0};
    if (gn_repr_open(argv[1], &ra, &e) || gn_repr_open(argv[2], &rb, &e)) {
        fprintf(stderr, "bench_albsweep: %s\n", e.msg);
        return 1;
    }
    gn_bsdf_src sa, sb;
    gn_repr_src(&ra, ra.kind == GN_REPR_XML ? 90 : 0, &sa);
    gn_repr_src(&rb, rb.kind == GN_REPR_XML ? 90 : 0, &sb);
    printf("%s against %s, %d² midpoint rule\n", argv[1], argv[2], n);
    printf("θi     R file   R src    ΔR %%    T file   T src    ΔT %%   ΔT in rings around -i "
           "(≤2 5 10 20 40 180°)\n");
    double emax_r = 0, emax_t = 0;
    for (double th = from; th <= to + 1e-9; th += step) {
        double r = th * M_PI / 180, i[3] = {sin(r), 0, cos(r)}, Ra, Ta, Rb, Tb, ta[NRING],
               tb[NRING];
        gn_src_albedo(&sa, i, n, &Ra, &Ta);
        gn_src_albedo(&sb, i, n, &Rb, &Tb);
        double dr = Rb > 0 ? 100 * (Ra / Rb - 1) : 0, dt = Tb > 0 ? 100 * (Ta / Tb - 1) : 0;
        emax_r = fmax(emax_r, fabs(dr));
        emax_t = fmax(emax_t, fabs(dt));
        printf("%5.1f  %.5f  %.5f  %+6.2f  %.5f  %.5f  %+6.2f ", th, Ra, Rb, dr, Ta, Tb, dt);
        if (Tb > 0) {
            rings(&sa, i, n, ta);
            rings(&sb, i, n, tb);
            for (int k = 0; k < NRING; k++)
                printf(" %+.4f", ta[k] - tb[k]);
        }
        printf("\n");
    }
    printf("max |ΔR| %.2f %%, max |ΔT| %.2f %%\n", emax_r, emax_t);
    gn_repr_close(&ra);
    gn_repr_close(&rb);
    return 0;
}
