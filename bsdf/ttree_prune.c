/* ttree_prune.c — from the master tree (ttree_master.c) to the tree that is written.
 *
 * Pruning is byte-optimal for a Lagrange multiplier λ (cost-complexity pruning): bottom
 * up, a node stays a leaf when its collapse error + λ·(its text bytes) is no more than the
 * best cost of its children + λ·(the branch's own bytes). Sweeping λ traces the smallest
 * tree for every error (ttree_build.c searches it). A node's collapse error is its squared
 * error e plus lk × its squared log error el (ttree_master.c), so that a leaf does not
 * straddle a zero edge or a tail. Mirror nodes (TT4 reciprocity) take their partner's
 * decision, so the pruned tree stays symmetric.
 *
 * Packing writes the pruned tree as a gn_ttree: a subtree becomes one leaf grid of side
 * 2^h (its leaves' values replicated) when that prints fewer bytes than the branch; a
 * mirror subtree is emitted from its partner with children permuted by σ, values rounded
 * to the printed "%.4g" so that the tree in memory equals the one read back from text.
 * A TT4 leaf kept at 3 or 4 digits may print its value with one digit fewer (a byte or two
 * less) where the pruning finds the error that adds worth less than the bytes. */
#include "ttree_build_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int sigma_child(int c)
{
    int c0 = c & 1, c1 = (c >> 1) & 1, c2 = (c >> 2) & 1, c3 = (c >> 3) & 1;
    return (1 - c2) | (1 - c3) << 1 | (1 - c0) << 2 | (1 - c1) << 3;
}

typedef struct pr {
    const tt_master *ms;
    double lam;
    int max_lg;
    uint8_t *mark;
    double *cost;
} pr;

static double dp(pr *p, size_t n)
{
    const tt_mnode *r = &p->ms->nd[n];
    if (r->mir >= 0) {
        p->mark[n] = p->mark[r->mir];
        return p->cost[n] = p->cost[r->mir];
    }
    double el = p->ms->lk * r->el; /* the log error's share (0 when off) */
    double leaf = r->e + el + p->lam * (r->len + 5), leaf2 = r->e2 + el + p->lam * (r->len2 + 5);
    uint8_t lm = 1;
    if (leaf2 < leaf) { /* the 2-digit value costs less error than its bytes are worth */
        leaf = leaf2;
        lm = 5;
    }
    if (r->kid < 0 || r->level >= p->max_lg) {
        p->mark[n] = lm;
        return p->cost[n] = leaf;
    }
    int nk = 1 << p->ms->rank;
    double br = p->lam * 4;
    for (int c = 0; c < nk; c++)
        br += dp(p, (size_t)r->kid + (size_t)c);
    int force = n == 0 && p->ms->rank == 3;
    p->mark[n] = !force && leaf <= br ? lm : 0;
    return p->cost[n] = p->mark[n] ? leaf : br;
}

/* dp over every node at once, children before parents: the nodes in reverse order, where
 * every branch's children lie after it (the master's layout: a node's child block is
 * allocated after the node) — the same sums in the same order as dp, so the same marks
 * and costs bit for bit, without the recursion. Returns −1, leaving a partial result,
 * where the layout is otherwise or the master has mirror nodes (TT4 reciprocity: their
 * partners are earlier siblings, which a reverse pass reaches after them); dp then. */
static int dp_flat(pr *p)
{
    const tt_master *ms = p->ms;
    size_t N = ms->n, nk = (size_t)1 << ms->rank;
    double lam = p->lam, lk = ms->lk;
    for (size_t n = N; n-- > 0;) {
        const tt_mnode *r = &ms->nd[n];
        if (r->mir >= 0)
            return -1;
        double el = lk * r->el;
        double leaf = r->e + el + lam * (r->len + 5), leaf2 = r->e2 + el + lam * (r->len2 + 5);
        uint8_t lm = 1;
        if (leaf2 < leaf) {
            leaf = leaf2;
            lm = 5;
        }
        if (r->kid < 0 || r->level >= p->max_lg) {
            p->mark[n] = lm;
            p->cost[n] = leaf;
            continue;
        }
        size_t k0 = (size_t)r->kid;
        if (k0 <= n || k0 + nk > N)
            return -1;
        double br = lam * 4;
        for (size_t c = 0; c < nk; c++)
            br += p->cost[k0 + c];
        int force = n == 0 && ms->rank == 3;
        p->mark[n] = !force && leaf <= br ? lm : 0;
        p->cost[n] = p->mark[n] ? leaf : br;
    }
    return 0;
}

/* Error and bytes of the pruned tree (mirrors counted as their partners). */
static void tally(const tt_master *ms, const uint8_t *mark, size_t n, double *err, double *bytes)
{
    while (ms->nd[n].mir >= 0)
        n = (size_t)ms->nd[n].mir;
    const tt_mnode *r = &ms->nd[n];
    if (mark[n] & 4) {
        *err += r->e2 + ms->lk * r->el;
        *bytes += r->len2 + 5;
        return;
    }
    if (mark[n]) {
        *err += r->e + ms->lk * r->el;
        *bytes += r->len + 5;
        return;
    }
    *bytes += 4;
    for (int c = 0; c < 1 << ms->rank; c++)
        tally(ms, mark, (size_t)r->kid + (size_t)c, err, bytes);
}

double tt_prune(const tt_master *ms, double lam, int max_lg, uint8_t *mark, double *cost,
                double *err)
{
    pr p = {.ms = ms, .lam = lam, .max_lg = max_lg, .mark = mark, .cost = cost};
    if (dp_flat(&p))
        dp(&p, 0);
    double e = 0, b = 0;
    tally(ms, mark, 0, &e, &b);
    if (err)
        *err = e;
    return b;
}

double tt_prune_lookup(const tt_master *ms, const uint8_t *mark, const double *x)
{
    int R = ms->rank;
    double p[4];
    const double top = nextafter(1.0, 0.0);
    for (int d = 0; d < R; d++)
        p[d] = x[d] < 0 ? 0 : x[d] > top ? top : x[d];
    size_t n = 0;
    for (;;) {
        while (ms->nd[n].mir >= 0) { /* the partner at σ of the local position */
            double q[4] = {1 - p[2], 1 - p[3], 1 - p[0], 1 - p[1]};
            for (int d = 0; d < 4; d++)
                p[d] = q[d] > top ? top : q[d];
            n = (size_t)ms->nd[n].mir;
        }
        if (mark[n] & 1) {
            float v = (mark[n] & 4) ? ms->nd[n].m2 : ms->nd[n].m;
            return v > 0 ? v : 0;
        }
        int c = 0;
        for (int d = 0; d < R; d++) {
            double s = 2 * p[d];
            int up = s >= 1;
            c |= up << d;
            p[d] = s - up;
        }
        n = (size_t)ms->nd[n].kid + (size_t)c;
    }
}

/* ------------------------------------------------------------------ packing */

typedef struct pk {
    const tt_master *ms;
    uint8_t *mark; /* bit 0 leaf, bit 1 emit as a grid */
    uint8_t *h;    /* height of the pruned subtree */
    gn_ttree *t;
    int fail;
} pk;

typedef struct hg {
    int h;
    double g;    /* Σ (len + 1) over the cells of a grid of height h */
    double best; /* bytes of the cheaper form */
} hg;

static hg plan(pk *k, size_t n)
{
    const tt_master *ms = k->ms;
    const tt_mnode *r = &ms->nd[n];
    hg out;
    if (k->mark[n] & 1) {
        out.h = 0;
        out.g = ((k->mark[n] & 4) ? r->len2 : r->len) + 1;
        out.best = out.g + 4;
        k->h[n] = 0;
        return out;
    }
    int R = ms->rank, nk = 1 << R;
    hg ch[16];
    int hmax = 0;
    double sb = 0;
    for (int c = 0; c < nk; c++) {
        size_t m = (size_t)r->kid + (size_t)c;
        if (ms->nd[m].mir >= 0) {
            ch[c] = ch[(size_t)ms->nd[m].mir - (size_t)r->kid];
        } else {
            ch[c] = plan(k, m);
        }
        hmax = ch[c].h > hmax ? ch[c].h : hmax;
        sb += ch[c].best;
    }
    out.h = hmax + 1;
    out.g = 0;
    for (int c = 0; c < nk; c++)
        out.g += ch[c].g * ldexp(1.0, R * (hmax - ch[c].h));
    int grid = out.h <= 10 && out.g <= sb && !(n == 0 && R == 3);
    if (grid)
        k->mark[n] |= 2;
    out.best = grid ? out.g + 4 : sb + 4;
    k->h[n] = (uint8_t)out.h;
    return out;
}

/* Round to the printed precision (what a reader of the text gets). */
static float printed(float v)
{
    if (!(v > 0))
        return 0;
    return gn_tt_round_gf(v, 4); /* = strtof of snprintf "%.4g" */
}

/* Fill the block of a grid of side `side` at cell origin org (block side bs) with the
 * pruned subtree n, mirrored when flag is set. */
static void fill(pk *k, size_t n, int flag, float *g, size_t side, const size_t *org, size_t bs)
{
    const tt_master *ms = k->ms;
    int R = ms->rank;
    while (ms->nd[n].mir >= 0) {
        n = (size_t)ms->nd[n].mir;
        flag ^= 1;
    }
    if (k->mark[n] & 1) {
        float v = printed((k->mark[n] & 4) ? ms->nd[n].m2 : ms->nd[n].m);
        size_t cnt = 1;
        for (int d = 0; d < R; d++)
            cnt *= bs;
        for (size_t j = 0; j < cnt; j++) {
            size_t r = j, idx = 0, mul = 1;
            for (int d = R - 1; d >= 0; d--) {
                idx += (org[d] + r % bs) * mul;
                r /= bs;
                mul *= side;
            }
            g[idx] = v;
        }
        return;
    }
    for (int c = 0; c < 1 << R; c++) {
        size_t o2[4];
        for (int d = 0; d < R; d++)
            o2[d] = org[d] + ((c >> d) & 1) * (bs / 2);
        int src = flag ? sigma_child(c) : c;
        fill(k, (size_t)ms->nd[n].kid + (size_t)src, flag, g, side, o2, bs / 2);
    }
}

static void emit(pk *k, size_t n, int flag, size_t slot)
{
    const tt_master *ms = k->ms;
    int R = ms->rank, nk = 1 << R;
    while (ms->nd[n].mir >= 0) {
        n = (size_t)ms->nd[n].mir;
        flag ^= 1;
    }
    gn_ttree *t = k->t;
    if (k->mark[n] & 3) {
        int h = (k->mark[n] & 1) ? 0 : k->h[n];
        size_t side = (size_t)1 << h, cnt = (size_t)1 << (R * h), v0;
        if (gn_tt_add_values(t, cnt, &v0)) {
            k->fail = 1;
            return;
        }
        t->lg[slot] = (uint8_t)h;
        t->off[slot] = v0;
        size_t org[4] = {0, 0, 0, 0};
        fill(k, n, flag, t->val + v0, side, org, side);
        return;
    }
    size_t k0;
    if (gn_tt_add_nodes(t, (size_t)nk, &k0)) {
        k->fail = 1;
        return;
    }
    t->kid[slot] = (int32_t)k0;
    for (int c = 0; c < nk && !k->fail; c++) {
        int src = flag ? sigma_child(c) : c;
        emit(k, (size_t)ms->nd[n].kid + (size_t)src, flag, k0 + (size_t)c);
    }
}

int tt_pack(const tt_master *ms, const uint8_t *mark, gn_ttree *t)
{
    pk k = {.ms = ms, .t = t};
    k.mark = malloc(ms->n);
    k.h = malloc(ms->n);
    if (!k.mark || !k.h) {
        free(k.mark);
        free(k.h);
        return GN_ENOMEM;
    }
    memcpy(k.mark, mark, ms->n);
    for (size_t j = 0; j < ms->n; j++)
        k.mark[j] &= 5;
    gn_ttree_free(t);
    gn_ttree_init(t, ms->rank);
    plan(&k, 0);
    size_t root;
    int rc = gn_tt_add_nodes(t, 1, &root);
    if (!rc)
        emit(&k, 0, 0, root);
    free(k.mark);
    free(k.h);
    return rc ? rc : k.fail ? GN_ENOMEM : 0;
}

/* The slot in t->val of the cell holding pos (the walk of gn_ttree_lookup, rank 3). */
static size_t slot_at(const gn_ttree *t, const double *pos)
{
    double p[3] = {pos[0], pos[1], pos[2]};
    size_t n = 0;
    while (t->kid[n] >= 0) {
        int c = 0;
        for (int d = 0; d < 3; d++) {
            double s = 2 * p[d];
            int up = s >= 1;
            c |= up << d;
            p[d] = s - up;
        }
        n = (size_t)t->kid[n] + (size_t)c;
    }
    size_t side = (size_t)1 << t->lg[n], idx = 0;
    for (int d = 0; d < 3; d++) {
        size_t k = (size_t)(p[d] * (double)side);
        idx = idx * side + (k >= side ? side - 1 : k);
    }
    return t->off[n] + idx;
}

/* Per column (2^13 of dimension 0, finer than any leaf) the four slots around the out
 * centre; a slot shared by several columns' quadruples gets the mean of their means. */
int tt_centre_even(gn_ttree *t, int digits)
{
    if (t->rank != 3 || t->nnodes == 0)
        return 0;
    double *num = calloc(t->nval, sizeof *num), *den = calloc(t->nval, sizeof *den);
    if (!num || !den) {
        free(num);
        free(den);
        return GN_ENOMEM;
    }
    const int ncol = 1 << 13;
    const double eps = 0x1p-30;
    for (int k = 0; k < ncol; k++) {
        double x0 = (k + 0.5) * 0.5 / ncol, m = 0;
        size_t s[4];
        for (int q = 0; q < 4; q++) {
            double pos[3] = {x0, 0.5 + ((q & 1) ? eps : -eps), 0.5 + ((q & 2) ? eps : -eps)};
            s[q] = slot_at(t, pos);
            double v = t->val[s[q]] > 0 ? t->val[s[q]] : 0;
            m += 0.25 * v; /* each quadrant alike, as a query a hair off normal averages */
        }
        for (int q = 0; q < 4; q++) {
            num[s[q]] += m;
            den[s[q]] += 1;
        }
    }
    for (size_t j = 0; j < t->nval; j++) {
        if (!(den[j] > 0))
            continue;
        double v = num[j] / den[j];
        char b[32];
        int old = gn_tt_fmt_g(t->val[j] > 0 ? t->val[j] : 0, 4, b);
        int dig = digits >= 1 && digits <= 4 ? digits : 4;
        float nv = gn_tt_round_gf((float)v, dig); /* what the text gives back */
        /* never a longer text than the value replaced (the size bound holds) */
        for (int prec = dig; prec >= 1 && v > 0 && gn_tt_fmt_g((double)nv, 4, b) > old; prec--)
            nv = gn_tt_round_gf((float)v, prec);
        if (v > 0 && gn_tt_fmt_g((double)nv, 4, b) > old)
            continue; /* keep the old value (cannot be shorter) */
        t->val[j] = v > 0 ? nv : 0;
    }
    free(num);
    free(den);
    return 0;
}
