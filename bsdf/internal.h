/* internal.h — private to bsdf/ (not part of the API, not included by bsdf.h): small
 * static inline vector helpers, the Schlick factors in their stable forms, refraction,
 * and the per-lobe column functions that basis.c, albedo.c and sample.c share. */
#ifndef GN_BSDF_INTERNAL_H
#define GN_BSDF_INTERNAL_H

#include "bsdf.h"

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static inline double v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void v3_set(double r[3], double x, double y, double z)
{
    r[0] = x;
    r[1] = y;
    r[2] = z;
}

/* r = a with z negated (the mirror image through the surface plane); r may alias a. */
static inline void v3_mirror(double r[3], const double a[3])
{
    r[0] = a[0];
    r[1] = a[1];
    r[2] = -a[2];
}

/* Normalise a in place; returns the squared length before (0: a left unchanged). */
static inline double v3_normalize(double a[3])
{
    double n2 = v3_dot(a, a);
    if (!(n2 > 0.0))
        return 0.0;
    double s = 1.0 / sqrt(n2);
    a[0] *= s;
    a[1] *= s;
    a[2] *= s;
    return n2;
}

/* (1 − c)^5 for c ∈ [0,1], without pow(). */
static inline double schlick_pow5(double c)
{
    double t = 1.0 - c, t2 = t * t;
    return t2 * t2 * t;
}

/* 1 − (1 − c)^5 = c·(1 + t + t² + t³ + t⁴), t = 1 − c: no cancellation as c → 0. */
static inline double schlick_1m(double c)
{
    double t = 1.0 - c;
    return c * (1.0 + t * (1.0 + t * (1.0 + t * (1.0 + t))));
}

/* Refract i (unit, i·h > 0) through the microfacet h (unit) into the medium whose index
 * relative to i's medium is eta (ηo/ηi). Writes o (unit, o·h < 0) and returns 1, or
 * returns 0 on total internal reflection. Satisfies −(i + eta·o) ∥ h. */
static inline int refract_dir(const double i[3], const double h[3], double eta, double o[3])
{
    double c = v3_dot(i, h);
    double inv = 1.0 / eta;
    double s2 = inv * inv * (1.0 - c * c);
    if (s2 >= 1.0)
        return 0;
    double ct = sqrt(1.0 - s2);
    double k = inv * c - ct;
    for (int j = 0; j < 3; j++)
        o[j] = -inv * i[j] + k * h[j];
    v3_normalize(o);
    return 1;
}

/* o = 2(i·h)h − i. */
static inline void reflect_dir(const double i[3], const double h[3], double o[3])
{
    double c = 2.0 * v3_dot(i, h);
    for (int j = 0; j < 3; j++)
        o[j] = c * h[j] - i[j];
}

/* Visible normals as spherical caps (Dupuy & Benyoub 2023): in the frame stretched by
 * (αx, αy, 1), the visible normals of the stretched direction vs are vs + c for c
 * uniform on the unit-sphere cap z ≥ −vs_z. vndf_stretch gives vs (unit), vndf_from_cap
 * maps a cap point c back to the unit microfacet normal h. */
static inline void vndf_stretch(const double v[3], double ax, double ay, double vs[3])
{
    v3_set(vs, ax * v[0], ay * v[1], v[2]);
    v3_normalize(vs);
}

static inline void vndf_from_cap(const double vs[3], const double c[3], double ax,
                                 double ay, double h[3])
{
    v3_set(h, ax * (c[0] + vs[0]), ay * (c[1] + vs[1]), c[2] + vs[2]);
    if (v3_normalize(h) == 0.0)
        v3_set(h, 0.0, 0.0, 1.0); /* c = −vs: a single point of measure zero */
}

/* ---- lobe columns (lobe_refl.c, lobe_walter.c, lobe_cal.c) ---- */

/* GGX reflection for i, o both front (iz, oz > 0): *a = D·Vi·Vo/4 (F = 1), *b = *a·(1 − i·h)^5. */
void gn_lobe_refl(const double i[3], const double o[3], double ax, double ay,
                  double *a, double *b);

/* Physical Walter refraction, i front (medium index ni), o back (index no), one of
 * ni, no equal to 1: the column including the Schlick factor at the lower-index-side
 * cosine; 0 outside χ⁺. */
double gn_lobe_walter(const double i[3], const double o[3], double alpha, double ni, double no);

/* Thin-sheet lobe, i front (iz > 0), o back (oz < 0). */
double gn_lobe_thin(const double i[3], const double o[3], double alpha);

/* WalterBSDF.cal transmission lobe, literal semantics; any sides with iz·oz < 0. */
double gn_lobe_cal(const double i[3], const double o[3], double alpha, double eta);

#endif
