/* ttree_holdout.c — held-out direction pairs for judging a tensor tree against its source,
 * drawn the way held-out measurements are (notes/interp.md §2): incident directions
 * spread over the hemisphere (TT3 uniform in θ, TT4 uniform in solid angle, θ ≤ 85°),
 * half of the out directions uniform in projected solid angle (θ ≤ 88°), half within 15°
 * of the source's maximum for that incidence — found here by a grid search on the out
 * square, not taken from the build. Both argument orders are scored for reflection, as
 * RADIANCE's renderer queries tree[o][i]. */
#include "ttree_build_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double rnd(uint64_t *s) /* splitmix64 → [0, 1) */
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

static void out_dir(double zo, double u, double v, double o[3])
{
    double d[2];
    gn_sc_square_to_disk(u, v, d);
    o[0] = d[0];
    o[1] = d[1];
    o[2] = zo * sqrt(fmax(0, 1 - d[0] * d[0] - d[1] * d[1]));
}

/* The out direction of the source's maximum for incidence i: a 24×24 search on the out
 * square, then two finer 9×9 searches around the best point. */
static void find_peak(const tt_fn *fn, const double i[3], double pk[3], size_t *evals)
{
    const gn_bsdf_src *src = fn->src;
    double bu = 0.5, bv = 0.5, best = -1, step = 1.0 / 24;
    for (int a = 0; a < 24; a++)
        for (int b = 0; b < 24; b++) {
            double o[3], u = (a + 0.5) * step, v = (b + 0.5) * step;
            out_dir(fn->zo, u, v, o);
            double f = src->eval(src->ctx, i, o);
            (*evals)++;
            if (f > best)
                best = f, bu = u, bv = v;
        }
    for (int round = 0; round < 2; round++) {
        double cu = bu, cv = bv;
        step /= 4;
        for (int a = -4; a <= 4; a++)
            for (int b = -4; b <= 4; b++) {
                double u = cu + a * step, v = cv + b * step, o[3];
                if (u < 0 || u >= 1 || v < 0 || v >= 1)
                    continue;
                out_dir(fn->zo, u, v, o);
                double f = src->eval(src->ctx, i, o);
                (*evals)++;
                if (f > best)
                    best = f, bu = u, bv = v;
            }
    }
    out_dir(fn->zo, bu, bv, pk);
}

/* A direction within `cap` radians of unit p (uniform in solid angle). */
static void in_cap(const double p[3], double cap, uint64_t *s, double o[3])
{
    double cz = 1 - rnd(s) * (1 - cos(cap)), sz = sqrt(fmax(0, 1 - cz * cz));
    double ph = 2 * M_PI * rnd(s);
    double t[3] = { 1, 0, 0 };
    if (fabs(p[0]) > 0.9)
        t[0] = 0, t[1] = 1;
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

int tt_holdout_make(tt_holdout *h, const tt_fn *fn, int n, uint64_t seed, size_t *evals)
{
    memset(h, 0, sizeof *h);
    const int per = 128;
    int ninc = n / per < 8 ? 8 : n / per;
    n = ninc * per;
    int R = fn->rank;
    h->n = n;
    h->rank = R;
    h->per = per;
    h->two = fn->zi * fn->zo > 0;
    h->pos_a = malloc((size_t)n * R * sizeof(double));
    h->pos_b = malloc((size_t)n * R * sizeof(double));
    h->f = malloc((size_t)n * sizeof(double));
    h->fb = malloc((size_t)n * sizeof(double));
    if (!h->pos_a || !h->pos_b || !h->f || !h->fb) {
        tt_holdout_free(h);
        return GN_ENOMEM;
    }
    const gn_bsdf_src *src = fn->src;
    uint64_t s = seed;
    const double deg = M_PI / 180, rmax = sin(88 * deg);
    for (int a = 0; a < ninc; a++) {
        double th, ph = 2 * M_PI * rnd(&s);
        if (R == 3)
            th = 85 * deg * rnd(&s);
        else
            th = acos(1 - rnd(&s) * (1 - cos(85 * deg)));
        double i[3] = { sin(th) * cos(ph), sin(th) * sin(ph), fn->zi * cos(th) }, pk[3];
        find_peak(fn, i, pk, evals);
        for (int b = 0; b < per; b++) {
            int k = a * per + b;
            double o[3];
            int near = b & 1;
            if (near) {
                int tries = 0;
                do
                    in_cap(pk, 15 * deg, &s, o);
                while (o[2] * fn->zo < 0.035 && ++tries < 100);
                if (tries >= 100)
                    near = 0;
            }
            if (!near) {
                double r = rmax * sqrt(rnd(&s)), p2 = 2 * M_PI * rnd(&s);
                o[0] = r * cos(p2);
                o[1] = r * sin(p2);
                o[2] = fn->zo * sqrt(1 - r * r);
            }
            double pa[4], pb[4];
            gn_ttree_pos(R, i, o, pa);
            gn_ttree_pos(R, o, i, pb);
            memcpy(h->pos_a + (size_t)k * R, pa, R * sizeof(double));
            memcpy(h->pos_b + (size_t)k * R, pb, R * sizeof(double));
            h->f[k] = src->eval(src->ctx, i, o);
            h->fb[k] = h->two ? src->eval(src->ctx, o, i) : h->f[k];
            *evals += 1 + h->two;
        }
    }
    return 0;
}

void tt_holdout_free(tt_holdout *h)
{
    free(h->pos_a);
    free(h->pos_b);
    free(h->f);
    free(h->fb);
    memset(h, 0, sizeof *h);
}

void tt_holdout_score(const tt_holdout *h, double (*look)(const void *, const double *),
                      const void *ctx, double *rel_rms, double *gap, double *gap_rms)
{
    double ea = 0, eb = 0, fa = 0, fb = 0, gmax = 0, g2 = 0, m2 = 0;
    double ia = 0, ib = 0, ja = 0, jb = 0, ba = 0, bb = 0; /* per incidence */
    int ninc = 0;
    for (int k = 0; k < h->n; k++) {
        double ta = look(ctx, h->pos_a + (size_t)k * h->rank);
        ea += (ta - h->f[k]) * (ta - h->f[k]);
        fa += h->f[k] * h->f[k];
        ia += (ta - h->f[k]) * (ta - h->f[k]);
        ja += h->f[k] * h->f[k];
        if (h->two) {
            double tb = look(ctx, h->pos_b + (size_t)k * h->rank);
            eb += (tb - h->fb[k]) * (tb - h->fb[k]);
            fb += h->fb[k] * h->fb[k];
            ib += (tb - h->fb[k]) * (tb - h->fb[k]);
            jb += h->fb[k] * h->fb[k];
            double mx = fmax(ta, tb);
            if (mx > 0)
                gmax = fmax(gmax, fabs(ta - tb) / mx);
            g2 += (ta - tb) * (ta - tb);
            m2 += 0.25 * (ta + tb) * (ta + tb);
        }
        if ((k + 1) % h->per == 0) {
            ba += ja > 0 ? ia / ja : 0;
            bb += jb > 0 ? ib / jb : 0;
            ia = ib = ja = jb = 0;
            ninc++;
        }
    }
    double ra = fa > 0 ? sqrt(ea / fa) : sqrt(ea);
    double rb = h->two ? (fb > 0 ? sqrt(eb / fb) : sqrt(eb)) : 0;
    if (ninc) {
        ra = fmax(ra, sqrt(ba / ninc));
        rb = h->two ? fmax(rb, sqrt(bb / ninc)) : 0;
    }
    *rel_rms = fmax(ra, rb);
    if (gap)
        *gap = gmax;
    if (gap_rms)
        *gap_rms = m2 > 0 ? sqrt(g2 / m2) : 0;
}
