/* grid.c — stage 1 of the fit (notes §4, §8): the projected cost on a grid, log-spaced in
 * α (4 points per decade down to α_min: the near-specular basin is invisible to a coarse
 * grid) and in η − 1, then the K best *distinct* grid points as starts. The two sides
 * share no parameter or coefficient (the Gram is block diagonal), so the reflection grid
 * over αr and the transmission grid over (αt, η) are scanned separately, each re-evaluating
 * only its own side's columns — the product grid's costs at the price of their sum.
 * Distinct: local minima first (by cost), then the best remaining points, never two within
 * one grid step of each other. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

#define NA_MAX 32
#define NE_MAX 16

typedef struct cand {
    double cost;
    int ia, ie;
} cand;

static int cmp_cand(const void *a, const void *b)
{
    double x = ((const cand *)a)->cost, y = ((const cand *)b)->cost;
    return (x > y) - (x < y);
}

static int log_grid(double lo, double hi, int per_decade, int max, double *v)
{
    int n = (int)floor(per_decade * log10(hi / lo) + 1e-9) + 1;
    if (n < 2)
        n = 2;
    if (n > max)
        n = max;
    for (int k = 0; k < n; k++)
        v[k] = lo * pow(hi / lo, (double)k / (n - 1));
    return n;
}

/* Pick up to k distinct points of a na × ne cost grid (ne = 1: 1-D) into out. */
static int pick(const double *cost, int na, int ne, int k, cand *out)
{
    cand all[NA_MAX * NE_MAX];
    int n = 0, nmin = 0;
    cand mins[NA_MAX * NE_MAX];
    for (int a = 0; a < na; a++)
        for (int e = 0; e < ne; e++) {
            double c = cost[a * ne + e];
            if (!isfinite(c))
                continue;
            all[n++] = (cand){c, a, e};
            int is_min = 1;
            for (int da = -1; da <= 1 && is_min; da++)
                for (int de = -1; de <= 1; de++) {
                    int aa = a + da, ee = e + de;
                    if ((da || de) && aa >= 0 && aa < na && ee >= 0 && ee < ne &&
                        cost[aa * ne + ee] < c) {
                        is_min = 0;
                        break;
                    }
                }
            if (is_min)
                mins[nmin++] = (cand){c, a, e};
        }
    qsort(mins, (size_t)nmin, sizeof *mins, cmp_cand);
    qsort(all, (size_t)n, sizeof *all, cmp_cand);
    int m = 0;
    for (int pass = 0; pass < 2; pass++) {
        const cand *src = pass ? all : mins;
        int ns = pass ? n : nmin;
        for (int j = 0; j < ns && m < k; j++) {
            int ok = 1;
            for (int q = 0; q < m && ok; q++)
                if (abs(out[q].ia - src[j].ia) <= 1 && abs(out[q].ie - src[j].ie) <= 1)
                    ok = 0;
            if (ok)
                out[m++] = src[j];
        }
    }
    return m;
}

int gn_grid_starts(gn_vp *vp, const gn_fit_opts *o, double starts[][3], int kmax)
{
    const gn_design *g = vp->g;
    double av[NA_MAX], ev[NE_MAX];
    int na = log_grid(g->lo[0], g->hi[0], 4, NA_MAX, av);
    /* η − 1 log-spaced */
    int ne = NE_MAX;
    for (int k = 0; k < ne; k++)
        ev[k] = 1.0 + (g->lo[2] - 1.0) * pow((g->hi[2] - 1.0) / (g->lo[2] - 1.0),
                                              (double)k / (ne - 1));
    (void)o;
    int kr = -1, kt = -1, ke = -1; /* positions in the fitted vector */
    for (int k = 0; k < g->nth; k++) {
        if (g->th_fp[k] == GN_FP_ALPHA_R)
            kr = k;
        if (g->th_fp[k] == GN_FP_ALPHA_T)
            kt = k;
        if (g->th_fp[k] == GN_FP_ETA)
            ke = k;
    }
    double th[3] = {0.1, 0.1, 1.5};
    for (int k = 0; k < g->nth; k++)
        th[k] = g->th_fp[k] == GN_FP_ETA ? 1.5 : 0.1;
    gn_vp_eval(vp, th, NULL, NULL);
    cand rc[GN_FIT_MAX_STARTS], tc[GN_FIT_MAX_STARTS];
    int nr = 0, nt = 0;
    double cost[NA_MAX * NE_MAX];
    if (kr >= 0) {
        for (int a = 0; a < na; a++) {
            th[kr] = av[a];
            cost[a] = gn_vp_eval_sides(vp, th, 1);
        }
        nr = pick(cost, na, 1, kmax, rc);
        th[kr] = av[rc[0].ia];
        gn_vp_eval_sides(vp, th, 1);
    }
    if (kt >= 0) {
        int nee = ke >= 0 ? ne : 1;
        for (int a = 0; a < na; a++)
            for (int e = 0; e < nee; e++) {
                th[kt] = av[a];
                if (ke >= 0)
                    th[ke] = ev[e];
                cost[a * nee + e] = gn_vp_eval_sides(vp, th, 2);
            }
        nt = pick(cost, na, nee, kmax, tc);
    }
    int n = 0;
    int nmax = nr > nt ? nr : nt;
    for (int k = 0; k < nmax && n < kmax; k++, n++) {
        if (kr >= 0)
            starts[n][kr] = av[rc[k % nr].ia];
        if (kt >= 0)
            starts[n][kt] = av[tc[k % nt].ia];
        if (ke >= 0)
            starts[n][ke] = ev[tc[k % nt].ie];
    }
    return n;
}
