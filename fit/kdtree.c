/* kdtree.c — a static 3-d tree for the k-nearest-neighbour queries of the solid-angle
 * weights (O(N log N) instead of the O(N²) that makes 300 k samples unusable, notes §8).
 * Implicit layout: the points' indices are permuted so that every range [lo, hi) of more
 * than LEAF points has its splitting point at mid = (lo + hi)/2, left half below, right half
 * above on the axis of largest spread (stored per node); smaller ranges are leaves scanned
 * whole. The coordinates are copied in that order, so a search reads memory in runs. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

#define LEAF 8 /* ranges this small are scanned, not split */

struct gn_kdtree {
    const double *p;
    size_t n;
    size_t *perm;
    unsigned char *axis; /* per position in perm */
    double *q;           /* p[perm[pos]] at 3·pos */
};

static double coord(const gn_kdtree *t, size_t pos, int ax)
{
    return t->p[3 * t->perm[pos] + ax];
}

static void swap_sz(size_t *a, size_t *b)
{
    size_t x = *a;
    *a = *b;
    *b = x;
}

/* Quickselect: reorder perm[lo, hi) so that position k holds the k-th smallest coordinate
 * on ax, smaller ones before, larger after. */
static void select_k(gn_kdtree *t, size_t lo, size_t hi, size_t k, int ax)
{
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        /* median of three as pivot, moved to hi-1 */
        double a = coord(t, lo, ax), b = coord(t, mid, ax), c = coord(t, hi - 1, ax);
        size_t piv = (a < b) ? ((b < c) ? mid : ((a < c) ? hi - 1 : lo))
                             : ((a < c) ? lo : ((b < c) ? hi - 1 : mid));
        swap_sz(&t->perm[piv], &t->perm[hi - 1]);
        double pv = coord(t, hi - 1, ax);
        size_t store = lo;
        for (size_t j = lo; j < hi - 1; j++)
            if (coord(t, j, ax) < pv)
                swap_sz(&t->perm[j], &t->perm[store++]);
        swap_sz(&t->perm[store], &t->perm[hi - 1]);
        if (k == store)
            return;
        if (k < store)
            hi = store;
        else
            lo = store + 1;
    }
}

static void build(gn_kdtree *t, size_t lo, size_t hi)
{
    while (hi - lo > LEAF) {
        double mn[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, mx[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
        for (size_t j = lo; j < hi; j++)
            for (int a = 0; a < 3; a++) {
                double v = coord(t, j, a);
                if (v < mn[a])
                    mn[a] = v;
                if (v > mx[a])
                    mx[a] = v;
            }
        int ax = 0;
        for (int a = 1; a < 3; a++)
            if (mx[a] - mn[a] > mx[ax] - mn[ax])
                ax = a;
        size_t mid = lo + (hi - lo) / 2;
        select_k(t, lo, hi, mid, ax);
        t->axis[mid] = (unsigned char)ax;
        build(t, lo, mid);
        lo = mid + 1; /* right half iteratively */
    }
    for (size_t j = lo; j < hi; j++)
        t->axis[j] = 0;
}

int gn_kdtree_build(gn_kdtree **out, const double *pts, size_t n)
{
    *out = NULL;
    gn_kdtree *t = calloc(1, sizeof *t);
    if (!t)
        return GN_ENOMEM;
    t->p = pts;
    t->n = n;
    t->perm = malloc((n ? n : 1) * sizeof *t->perm);
    t->axis = malloc(n ? n : 1);
    t->q = malloc((n ? 3 * n : 1) * sizeof *t->q);
    if (!t->perm || !t->axis || !t->q) {
        gn_kdtree_free(t);
        return GN_ENOMEM;
    }
    for (size_t j = 0; j < n; j++)
        t->perm[j] = j;
    build(t, 0, n);
    for (size_t j = 0; j < n; j++)
        for (int a = 0; a < 3; a++)
            t->q[3 * j + a] = pts[3 * t->perm[j] + a];
    *out = t;
    return 0;
}

void gn_kdtree_free(gn_kdtree *t)
{
    if (!t)
        return;
    free(t->perm);
    free(t->axis);
    free(t->q);
    free(t);
}

typedef struct knn {
    const gn_kdtree *t;
    const double *q;
    long self;
    int k, m;    /* wanted, found */
    size_t *idx; /* sorted ascending by d2 */
    double *d2;
    double r2; /* while fewer than k are found: the k-th distance is known to be ≤ r2 */
} knn;

/* Whether a point (or a subtree's half-space) at squared distance d2 can still enter. */
static int may_enter(const knn *s, double d2)
{
    return s->m < s->k ? d2 <= s->r2 : d2 < s->d2[s->m - 1];
}

static void offer(knn *s, size_t id, double d2)
{
    if (!may_enter(s, d2))
        return;
    int j = s->m < s->k ? s->m++ : s->m - 1;
    while (j > 0 && s->d2[j - 1] > d2) {
        s->d2[j] = s->d2[j - 1];
        s->idx[j] = s->idx[j - 1];
        j--;
    }
    s->d2[j] = d2;
    s->idx[j] = id;
}

static void search(knn *s, size_t lo, size_t hi)
{
    const gn_kdtree *t = s->t;
    const double *qq = s->q;
    if (hi - lo <= LEAF) {
        for (size_t j = lo; j < hi; j++) {
            const double *p = &t->q[3 * j];
            double dx = p[0] - qq[0], dy = p[1] - qq[1], dz = p[2] - qq[2];
            size_t id = t->perm[j];
            if ((long)id != s->self)
                offer(s, id, dx * dx + dy * dy + dz * dz);
        }
        return;
    }
    size_t mid = lo + (hi - lo) / 2;
    size_t id = t->perm[mid];
    const double *p = &t->q[3 * mid];
    double dx = p[0] - qq[0], dy = p[1] - qq[1], dz = p[2] - qq[2];
    if ((long)id != s->self)
        offer(s, id, dx * dx + dy * dy + dz * dz);
    int ax = t->axis[mid];
    double diff = qq[ax] - p[ax];
    if (diff < 0) {
        search(s, lo, mid);
        if (may_enter(s, diff * diff))
            search(s, mid + 1, hi);
    } else {
        search(s, mid + 1, hi);
        if (may_enter(s, diff * diff))
            search(s, lo, mid);
    }
}

const size_t *gn_kdtree_order(const gn_kdtree *t)
{
    return t->perm;
}

int gn_kdtree_knn(const gn_kdtree *t, const double q[3], long self, int k, size_t *idx, double *d2)
{
    if (k > 32)
        k = 32;
    if (k <= 0)
        return 0;
    knn s = {t, q, self, k, 0, idx, d2, INFINITY};
    search(&s, 0, t->n);
    return s.m;
}

int gn_kdtree_knn_at(const gn_kdtree *t, size_t pos, int k, size_t *idx, double *d2)
{
    if (k > 32)
        k = 32;
    if (k <= 0)
        return 0;
    const double *q = &t->q[3 * pos];
    /* the k-th smallest distance to the storage neighbours pos ± WIN bounds the k-th
     * nearest one's: the search then prunes from its first step. Eight of them, as many
     * as the weights' k: a wider window costs more than it prunes (callgrind, one
     * walter-iso file: ±8 1.06×, ±16 1.35× the instructions of ±4) */
    enum { WIN = 4 };
    double best[2 * WIN];
    int nb = 0;
    size_t lo = pos >= WIN ? pos - WIN : 0, hi = pos + WIN + 1 < t->n ? pos + WIN + 1 : t->n;
    for (size_t j = lo; j < hi; j++) {
        if (j == pos)
            continue;
        const double *p = &t->q[3 * j];
        double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2],
               dd = dx * dx + dy * dy + dz * dz;
        int i = nb++;
        while (i > 0 && best[i - 1] > dd) {
            best[i] = best[i - 1];
            i--;
        }
        best[i] = dd;
    }
    knn s = {t, q, (long)t->perm[pos], k, 0, idx, d2, nb >= k ? best[k - 1] : INFINITY};
    search(&s, 0, t->n);
    return s.m;
}
