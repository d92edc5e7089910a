/* bsdf_tu.h — helpers the bsdf tests share: Gauss–Legendre nodes on [0, 1] computed here by
 * Newton's method (independent of the library's own quadrature), and a seeded xorshift
 * generator with uniform random directions. Each test keeps its own generator state. */
#ifndef GN_BSDF_TU_H
#define GN_BSDF_TU_H

#include <math.h>
#include <stdint.h>

/* n Gauss–Legendre nodes x and weights w on [0, 1] (the weights sum to 1). */
static inline void tu_gauss01(int n, double *x, double *w)
{
    for (int k = 0; k < n; k++) {
        double z = cos(M_PI * (k + 0.75) / (n + 0.5)), p0 = 1, p1 = z, dp = 1;
        for (int it = 0; it < 100; it++) {
            p0 = 1, p1 = z;
            for (int j = 2; j <= n; j++) {
                double p2 = ((2.0 * j - 1) * z * p1 - (j - 1.0) * p0) / j;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1);
            double dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-15)
                break;
        }
        p0 = 1, p1 = z;
        for (int j = 2; j <= n; j++) {
            double p2 = ((2.0 * j - 1) * z * p1 - (j - 1.0) * p0) / j;
            p0 = p1;
            p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1);
        x[k] = 0.5 * (1 + z);
        w[k] = 1 / ((1 - z * z) * dp * dp);
    }
}

/* Uniform in [0, 1) from the xorshift state *s. */
static inline double tu_xorshift(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return (double)(*s >> 11) * 0x1.0p-53;
}

/* A uniform random unit vector (cos θ first, then azimuth, from *s). */
static inline void tu_rdir(uint64_t *s, double v[3])
{
    double z = 2 * tu_xorshift(s) - 1, ph = 2 * M_PI * tu_xorshift(s), st = sqrt(1 - z * z);
    v[0] = st * cos(ph);
    v[1] = st * sin(ph);
    v[2] = z;
}

#endif
