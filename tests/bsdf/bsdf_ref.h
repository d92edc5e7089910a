/* bsdf_ref.h — the independent reference of the Walter 2007 family: the naive textbook
 * formulas (tan²θ, cos⁴θ, Walter 2007 eq. 21 with η_i, η_o, G1 = 2/(1 + √(1 + α²tan²θ))
 * with χ⁺, 1/(4|iz||oz|)) in long double, written apart from bsdf/'s stable forms. Used by
 * test_bsdf_ref.c and by the test-data generator (tests/data/gen_mountain.c) for the exact
 * truth values the library is then checked against. Header-only, test code only. */
#ifndef GN_BSDF_REF_H
#define GN_BSDF_REF_H

#include "bsdf.h"

#include <math.h>

typedef long double ld; /* the reference's precision */
typedef struct {
    ld x, y, z;
} lv;

static const ld PI_L = 3.141592653589793238462643383279502884L;

static inline ld ref_dot(lv a, lv b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

static inline lv ref_nrm(lv a)
{
    ld n = sqrtl(ref_dot(a, a));
    lv r = { a.x / n, a.y / n, a.z / n };
    return r;
}

static inline lv ref_sadd(ld s, lv a, ld t, lv b)
{
    lv r = { s * a.x + t * b.x, s * a.y + t * b.y, s * a.z + t * b.z };
    return r;
}

/* Textbook anisotropic GGX NDF (Heitz 2014 eq. 83 form), h unit with hz > 0. */
static inline ld ref_D(lv h, ld ax, ld ay)
{
    if (h.z <= 0)
        return 0;
    ld c2 = h.z * h.z, s2 = h.x * h.x + h.y * h.y; /* cos²θ, sin²θ */
    ld tan2 = s2 / c2;
    ld cp2 = s2 > 0 ? h.x * h.x / s2 : 1, sp2 = s2 > 0 ? h.y * h.y / s2 : 0;
    ld e = 1 + tan2 * (cp2 / (ax * ax) + sp2 / (ay * ay));
    return 1 / (PI_L * ax * ay * c2 * c2 * e * e);
}

/* Smith G1 with χ⁺((v·h)/(v·n)), n = +z, h oriented to +z. */
static inline ld ref_G1(lv v, lv h, ld ax, ld ay)
{
    if (ref_dot(v, h) / v.z <= 0)
        return 0;
    ld c2 = v.z * v.z, s2 = v.x * v.x + v.y * v.y;
    ld tan2 = s2 / c2;
    ld cp2 = s2 > 0 ? v.x * v.x / s2 : 1, sp2 = s2 > 0 ? v.y * v.y / s2 : 0;
    ld a2 = cp2 * ax * ax + sp2 * ay * ay;
    return 2 / (1 + sqrtl(1 + a2 * tan2));
}

static inline ld ref_schlick(ld f0, ld c)
{
    return f0 + (1 - f0) * powl(1 - c, 5);
}

/* 1 − Schlick = (1 − f0)(1 − (1 − c)^5), the latter as −expm1(5 log1p(−c)) */
static inline ld schlick_1m_ref(ld f0, ld c)
{
    if (c > 1)
        c = 1; /* |v·h| may round above 1 */
    return (1 - f0) * -expm1l(5 * log1pl(-c));
}

/* The model from the paper's parameters, textbook forms, long double. */
static inline ld ref_f(const gn_walter_params *p, const double id[3], const double od[3])
{
    /* the double inputs as they are (not renormalised): both sides evaluate the same
     * function of the same vectors, so only the formulas' own rounding is compared */
    lv i = { id[0], id[1], id[2] }, o = { od[0], od[1], od[2] };
    if (i.z * o.z == 0)
        return 0;
    ld ax = p->alpha_r, ay = p->alpha_r, at = p->alpha_t;
    if (p->model == GN_MODEL_ANISO) {
        ax = p->alpha_rx;
        ay = p->alpha_ry;
    }
    if (i.z * o.z > 0) { /* reflection; the back side is the mirror image */
        if (i.z < 0) {
            i.z = -i.z;
            o.z = -o.z;
        }
        lv h = ref_nrm(ref_sadd(1, i, 1, o));
        ld F = ref_schlick(p->f0r, ref_dot(i, h));
        return p->kd / PI_L +
               p->ksr * F * ref_D(h, ax, ay) * ref_G1(i, h, ax, ay) * ref_G1(o, h, ax, ay) /
                   (4 * fabsl(i.z) * fabsl(o.z));
    }
    ld f = p->kdt / PI_L;
    if (p->model == GN_MODEL_THIN) {
        if (i.z < 0) {
            i.z = -i.z;
            o.z = -o.z;
        }
        lv m = { o.x, o.y, -o.z };
        lv h = ref_nrm(ref_sadd(1, i, 1, m));
        f += p->kst * schlick_1m_ref(p->f0t, ref_dot(i, h)) * ref_D(h, at, at) * ref_G1(i, h, at, at) * ref_G1(m, h, at, at) /
             (4 * fabsl(i.z) * fabsl(m.z));
    } else if (p->model == GN_MODEL_WALTER) {
        /* front medium eta_i, back medium eta_o; the light comes from i's side */
        ld ni = i.z > 0 ? p->eta_i : p->eta_o, no = i.z > 0 ? p->eta_o : p->eta_i;
        lv h = ref_nrm(ref_sadd(-ni, i, -no, o));
        if (h.z < 0)
            h = ref_sadd(-1, h, 0, h);
        ld ih = ref_dot(i, h), oh = ref_dot(o, h);
        ld G = ref_G1(i, h, at, at) * ref_G1(o, h, at, at); /* includes χ⁺ */
        if (G > 0) {
            ld c = ni < no ? fabsl(ih) : fabsl(oh); /* lower-index side */
            ld den = ni * ih + no * oh;
            f += fabsl(ih) * fabsl(oh) / (fabsl(i.z) * fabsl(o.z)) * no * no * p->kst * schlick_1m_ref(p->f0t, c) *
                 ref_D(h, at, at) * G / (den * den);
        }
    }
    return f;
}

#endif
