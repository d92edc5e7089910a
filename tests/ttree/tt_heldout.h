/* tt_heldout.h — held-out checking of tensor trees, shared by tests/ttree and
 * bench/bench_ttree.c, independent of the builder: RADIANCE-style query of a tree (side
 * checks, the transmission swap that puts the +z vector in the incident slot, then
 * gn_ttree_pos + gn_ttree_lookup) and held-out sets drawn as in notes/interp.md §2:
 * 17 incidences θi = 2.5°, 7.5°, …, 82.5° (random φi), per incidence half of the out
 * directions uniform in solid angle to θo ≤ 88°, half within 15° of the specular or
 * (Snell) refracted direction; truth from the long-double textbook reference bsdf_ref.h. */
#ifndef GN_TT_HELDOUT_H
#define GN_TT_HELDOUT_H

#include "bsdf.h"
#include "bsdf_ref.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

static inline double tth_rnd(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

/* The tree's value for RADIANCE's SDqueryTre(in, out) on component part (0 when the
 * sides do not match the part). */
static inline double tth_query(const gn_ttree *t, gn_part part, const double in[3],
                               const double out[3])
{
    const double *a = in, *b = out;
    switch (part) {
    case GN_PART_RF:
        if (in[2] < 0 || out[2] < 0)
            return 0;
        break;
    case GN_PART_RB:
        if (in[2] > 0 || out[2] > 0)
            return 0;
        break;
    case GN_PART_TF: /* the +z vector goes in the incident slot */
        if (out[2] > 0) {
            if (in[2] > 0)
                return 0;
            a = out, b = in;
        } else if (in[2] < 0)
            return 0;
        break;
    case GN_PART_TB:
        if (in[2] > 0) {
            if (out[2] > 0)
                return 0;
            a = out, b = in;
        } else if (out[2] < 0)
            return 0;
        break;
    }
    double pos[4] = { 0, 0, 0, 0 };
    gn_ttree_pos(t->rank, a, b, pos);
    return gn_ttree_lookup(t, pos);
}

typedef struct tth_set {
    int n, ninc;
    double (*i)[3], (*o)[3];
    double *f, *fb; /* truth f(i,o) and f(o,i) */
    double *thi;    /* θi of pair k (degrees) */
} tth_set;

static inline void tth_cap(const double p[3], double cap, uint64_t *s, double o[3])
{
    double cz = 1 - tth_rnd(s) * (1 - cos(cap)), sz = sqrt(fmax(0, 1 - cz * cz));
    double ph = 2 * M_PI * tth_rnd(s);
    double t[3] = { fabs(p[0]) > 0.9 ? 0 : 1, fabs(p[0]) > 0.9 ? 1 : 0, 0 };
    double a[3] = { p[1] * t[2] - p[2] * t[1], p[2] * t[0] - p[0] * t[2],
                    p[0] * t[1] - p[1] * t[0] };
    double an = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (int k = 0; k < 3; k++)
        a[k] /= an;
    double b[3] = { p[1] * a[2] - p[2] * a[1], p[2] * a[0] - p[0] * a[2],
                    p[0] * a[1] - p[1] * a[0] };
    for (int k = 0; k < 3; k++)
        o[k] = cz * p[k] + sz * (cos(ph) * a[k] + sin(ph) * b[k]);
}

/* A held-out set for part (rf or tf/tb: light from the side of the part's incident
 * slot), per pairs per incidence, truth from bsdf_ref's ref_f with parameters p. */
static inline int tth_make(tth_set *h, const gn_walter_params *p, gn_part part, int per,
                           uint64_t seed)
{
    const double deg = M_PI / 180;
    h->ninc = 17;
    h->n = h->ninc * per;
    h->i = malloc(sizeof *h->i * (size_t)h->n);
    h->o = malloc(sizeof *h->o * (size_t)h->n);
    h->f = malloc(sizeof *h->f * (size_t)h->n);
    h->fb = malloc(sizeof *h->fb * (size_t)h->n);
    h->thi = malloc(sizeof *h->thi * (size_t)h->n);
    if (!h->i || !h->o || !h->f || !h->fb || !h->thi)
        return -1;
    double zi = (part == GN_PART_RF || part == GN_PART_TF) ? 1 : -1;
    double zo = (part == GN_PART_RF || part == GN_PART_TB) ? 1 : -1;
    double eta = p->eta_o / p->eta_i;
    uint64_t s = seed;
    for (int a = 0; a < h->ninc; a++) {
        double th = (2.5 + 5 * a) * deg, ph = 2 * M_PI * tth_rnd(&s);
        double i[3] = { sin(th) * cos(ph), sin(th) * sin(ph), zi * cos(th) }, pk[3];
        if (zi * zo > 0) {
            pk[0] = -i[0], pk[1] = -i[1], pk[2] = i[2];
        } else { /* Snell: n_i sin θi = n_o sin θo, n = 1 front, eta back */
            double r = zi > 0 ? 1 / eta : eta, st = r * sin(th);
            if (st >= 1) {
                pk[0] = -i[0], pk[1] = -i[1], pk[2] = -i[2];
            } else {
                double ct = sqrt(1 - st * st);
                pk[0] = -i[0] / sin(th) * st, pk[1] = -i[1] / sin(th) * st, pk[2] = zo * ct;
            }
        }
        for (int b = 0; b < per; b++) {
            int k = a * per + b;
            double o[3];
            int near = b & 1, tries = 0;
            if (near) {
                do
                    tth_cap(pk, 15 * deg, &s, o);
                while (o[2] * zo < cos(88 * deg) && ++tries < 100);
                near = tries < 100;
            }
            if (!near) {
                double z = cos(88 * deg) + (1 - cos(88 * deg)) * tth_rnd(&s);
                double q = 2 * M_PI * tth_rnd(&s), r = sqrt(1 - z * z);
                o[0] = r * cos(q), o[1] = r * sin(q), o[2] = zo * z;
            }
            for (int c = 0; c < 3; c++)
                h->i[k][c] = i[c], h->o[k][c] = o[c];
            h->f[k] = (double)ref_f(p, i, o);
            /* the swapped query: reflection f(o,i); transmission is read with the +z
             * vector incident whatever the order, so its truth stays f(i,o) */
            h->fb[k] = zi * zo > 0 ? (double)ref_f(p, o, i) : h->f[k];
            h->thi[k] = th / deg;
        }
    }
    return 0;
}

static inline void tth_free(tth_set *h)
{
    free(h->i);
    free(h->o);
    free(h->f);
    free(h->fb);
    free(h->thi);
}

/* Relative RMS √(Σ(t−f)²/Σf²) of the tree in the order (i,o) → *ra and (o,i) → *rb, over
 * the pairs with θi ≤ thmax; *gap the RMS reciprocity gap √(Σ(ta−tb)²/Σ((ta+tb)/2)²). */
static inline void tth_score(const gn_ttree *t, gn_part part, const tth_set *h, double thmax,
                             double *ra, double *rb, double *gap)
{
    double ea = 0, eb = 0, fa = 0, fb = 0, g2 = 0, m2 = 0;
    for (int k = 0; k < h->n; k++) {
        if (h->thi[k] > thmax)
            continue;
        double ta = tth_query(t, part, h->i[k], h->o[k]);
        double tb = tth_query(t, part, h->o[k], h->i[k]);
        ea += (ta - h->f[k]) * (ta - h->f[k]);
        eb += (tb - h->fb[k]) * (tb - h->fb[k]);
        fa += h->f[k] * h->f[k];
        fb += h->fb[k] * h->fb[k];
        g2 += (ta - tb) * (ta - tb);
        m2 += 0.25 * (ta + tb) * (ta + tb);
    }
    *ra = fa > 0 ? sqrt(ea / fa) : 0;
    *rb = fb > 0 ? sqrt(eb / fb) : 0;
    if (gap)
        *gap = m2 > 0 ? sqrt(g2 / m2) : 0;
}

#endif
