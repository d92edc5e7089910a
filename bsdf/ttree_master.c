/* ttree_master.c — the builder's master tree: a top-down adaptive subdivision of the grid
 * [0,1)^rank. Every visited cell is sampled at the centres of its 2^rank children (a
 * stratified estimate of its mean and variance); it is split while its weighted variance
 * estimate (weight × volume × variance) exceeds ms->thr, down to ms->max_lg, and always
 * above ms->min_lg; from ms->uni_lg on (the caller's max_lg when it asks for deeper local
 * refinement) only cells whose samples still vary like a peak's split. A leaf whose
 * samples still vary (spread > 35 % of the mean plus 2 % of the RMS level) is super-sampled
 * on a stratified grid (TT3 4^3; TT4 3^4 = 81 points, and 4^4 only where those still move
 * the 2^4 mean by more than 3 %: a third of the evaluations of 4^4 everywhere, the same
 * held-out error and cell means), so its value is the cell mean even for a narrow peak; smooth
 * leaves keep their 2^rank-point mean (one source slice per incident sample position,
 * each out direction mapped once per cell). A branch holds the mean of its children and
 * the weighted squared error of collapsing it (ttree_prune.c uses both), and the same for
 * the log error ln((f + ε)/(m + ε)) (ε = TT_LEPS, sums of ln(f + ε) like those of f): with
 * ms->lk > 0 a cell also splits where its samples spread in ln(f + ε) (lk·W·var of the logs
 * above the threshold), so that a leaf does not straddle a zero edge or a tail. Values are
 * kept to ms->digits significant digits (gn_ttree_opts.digits; by default TT4 3, 0.5 % at
 * most, TT3 all; 2 under a size bound: 5 % at most, ~1.5 % RMS, far below a cell's error
 * there), which "%.4g" then prints without the rest: a byte or two a value less, more
 * cells in the same bytes.
 *
 * Threads: the top levels (down to a fixed level) are laid out by the calling thread;
 * their cells are work items taken by nthreads workers from a shared counter, each
 * growing its own node pool, spliced into one array at the end. Memory is O(nodes) plus
 * per-thread sample buffers; no dense 2^(rank·max_lg) array exists anywhere.
 *
 * TT4 reciprocity (fn.recip): the reader's positions of (i,o) and (o,i) are x and
 * σ(x) = (1−x2, 1−x3, 1−x0, 1−x1). A cell's partner under σ is built once: only one of
 * each partner pair is sampled; the other is a mirror node (mir) that the packer emits
 * with children permuted by σ. A cell that is its own partner is built from
 * reciprocity-averaged values with its children paired the same way. Every cell of a
 * reciprocal tree is sampled with (f(i,o) + f(o,i))/2 and weighted symmetrically, so a
 * cell and its partner would get the same decisions anyway; the mirror makes the values
 * bitwise equal. */
#include "ttree_build_internal.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct agg {
    double V, M1, A, B, C; /* Σ vol, Σ vol·m, Σ W, Σ W·m, Σ W·(m² + var), W = weight·vol */
    double LB, LC;         /* Σ W·lb, Σ W·(lb² + var of ln(f + ε)): the log error's sums */
} agg;

typedef struct item {
    int level, self;
    uint32_t ix[4];
    size_t node; /* in the master's top array */
    int worker;  /* whose pool holds the subtree */
    tt_mnode res;
    agg a;
} item;

/* TT3's cell weights by level: tt_weight of a rank-3 cell depends on its level and its
 * incident index ix[0] alone, and the cells a depth-first walk visits at one level come in
 * runs of the same ix[0] (four of a branch's eight children share it). */
#define WM_LEVELS 13 /* TT3: levels 0 … 12 */
typedef struct wmemo {
    uint32_t ix0[WM_LEVELS];
    double w[WM_LEVELS];
    uint8_t ok[WM_LEVELS];
} wmemo;

/* tt_weight(fn, lo, wd) of the cell (level, ix), from m when it holds that cell's
 * incident index at that level (the same value: the same call made before). */
static double weight_at(const tt_fn *fn, wmemo *m, int level, const uint32_t *ix, const double *lo,
                        double wd)
{
    if (fn->rank != 3 || level >= WM_LEVELS)
        return tt_weight(fn, lo, wd);
    if (!m->ok[level] || m->ix0[level] != ix[0]) {
        m->w[level] = tt_weight(fn, lo, wd);
        m->ix0[level] = ix[0];
        m->ok[level] = 1;
    }
    return m->w[level];
}

typedef struct worker {
    tt_master *ms;
    wmemo wm;
    tt_mnode *nd;
    size_t n, cap;
    size_t evals;
    double *x, *v;
    int fail;
    int id;
    int capped; /* a split was refused by ms->node_cap */
    struct shared *sh;
} worker;

typedef struct shared {
    pthread_mutex_t mu;
    item *items;
    size_t nitems, next, done;
    void (*progress)(void *, double);
    void *pctx;
    atomic_size_t nodes; /* the master's nodes plus every pool's (ms->node_cap) */
} shared;

/* σ on child bits: (c0,c1,c2,c3) → (1−c2, 1−c3, 1−c0, 1−c1). */
static int sigma_child(int c)
{
    int c0 = c & 1, c1 = (c >> 1) & 1, c2 = (c >> 2) & 1, c3 = (c >> 3) & 1;
    return (1 - c2) | (1 - c3) << 1 | (1 - c0) << 2 | (1 - c1) << 3;
}

/* Length of v printed "%.4g" (v ≥ 0; 0 prints "0"), exactly as the text will have it. */
static uint8_t val_len(float v)
{
    if (!(v > 0))
        return 1;
    char b[32];
    return (uint8_t)gn_tt_fmt_g((double)v, 4, b);
}

static int pool_add(worker *w, size_t n, size_t *first)
{
    if (w->n + n > w->cap) {
        size_t cap = w->cap ? w->cap * 2 : 1024;
        while (cap < w->n + n)
            cap *= 2;
        tt_mnode *nd = realloc(w->nd, cap * sizeof *nd);
        if (!nd)
            return GN_ENOMEM;
        w->nd = nd;
        w->cap = cap;
    }
    *first = w->n;
    w->n += n;
    return 0;
}

/* max(v, 0), NaN as 0: fmax(v, 0) without libm's call (the same value, up to the sign
 * of a zero, which no sum or comparison here tells apart). */
static inline double pos0(double v)
{
    return v > 0 ? v : 0;
}

/* ln(v + ε), negative values as 0: the log error's variable. */
static double lnv(double v)
{
    return log(pos0(v) + TT_LEPS);
}

/* Sample a cell on an s^rank stratified grid; returns the mean, *var the population
 * variance, *spread (max − min), *lmean and *lvar the mean and population variance of
 * ln(v + ε). */
static double sample_cell(worker *w, const double *lo, double wd, int s, double *var,
                          double *spread, double *lmean, double *lvar)
{
    const tt_fn *fn = &w->ms->fn;
    int R = fn->rank, ni = R == 3 ? s : s * s, no = s * s, n = ni * no;
    double *xi = w->x, *xo = w->x + 2 * ni, *scratch = w->x + 2 * ni + 2 * no;
    for (int a = 0; a < ni; a++) {
        if (R == 3) {
            xi[a] = lo[0] + (a + 0.5) * wd / s;
        } else {
            xi[2 * a] = lo[0] + ((a / s) + 0.5) * wd / s;
            xi[2 * a + 1] = lo[1] + ((a % s) + 0.5) * wd / s;
        }
    }
    for (int b = 0; b < no; b++) {
        xo[2 * b] = lo[R - 2] + ((b / s) + 0.5) * wd / s;
        xo[2 * b + 1] = lo[R - 1] + ((b % s) + 0.5) * wd / s;
    }
    tt_eval_grid(fn, ni, xi, no, xo, w->v, scratch, &w->evals);
    double sum = 0, mn = w->v[0], mx = w->v[0];
    for (int k = 0; k < n; k++) {
        sum += w->v[k];
        mn = w->v[k] < mn ? w->v[k] : mn; /* finite values (tt_eval_grid) */
        mx = w->v[k] > mx ? w->v[k] : mx;
    }
    double m = sum / n, ss = 0;
    for (int k = 0; k < n; k++)
        ss += (w->v[k] - m) * (w->v[k] - m);
    *var = ss / n;
    *spread = mx - mn;
    double ls = 0, lss = 0;
    for (int k = 0; k < n; k++) { /* the values are not needed again: their logs replace them */
        w->v[k] = lnv(w->v[k]);
        ls += w->v[k];
    }
    ls /= n;
    for (int k = 0; k < n; k++)
        lss += (w->v[k] - ls) * (w->v[k] - ls);
    *lmean = ls;
    *lvar = lss / n;
    return m;
}

/* A leaf's aggregate from what its node keeps (the float value and error), so that a
 * master refined in place (tt_master_refine) recomputes every branch bit for bit. */
static void leaf_agg(agg *a, double vol, double W, const tt_mnode *r)
{
    double m = r->m;
    a->V = vol;
    a->M1 = vol * m;
    a->A = W;
    a->B = W * m;
    a->C = W * m * m + r->e;
    /* el = W·(lvar + (lb − ln(m + ε))²) */
    double d = (double)r->lb - lnv(m);
    a->LB = W * r->lb;
    a->LC = W * (double)r->lb * r->lb + pos0((double)r->el - W * d * d);
}

static void agg_add(agg *s, const agg *a)
{
    s->V += a->V;
    s->M1 += a->M1;
    s->A += a->A;
    s->B += a->B;
    s->C += a->C;
    s->LB += a->LB;
    s->LC += a->LC;
}

/* v to the significant digits the values keep (ms->digits, gn_ttree_opts.digits: 2 or 3;
 * 4: all, the text prints 4 and the packer rounds to them). */
static double keep_digits(int dig, double v)
{
    if (dig >= 4 || !(v > 0))
        return v;
    return gn_tt_round_g(v, dig); /* = strtod of snprintf "%.{dig}g" */
}

/* Branch node values from the children's aggregate. */
static tt_mnode branch_node(int dig, int32_t kid, int level, const agg *a)
{
    tt_mnode r = {.kid = kid, .mir = -1, .level = (uint8_t)level};
    double m = keep_digits(dig, a->V > 0 ? a->M1 / a->V : 0);
    double e = a->C - 2 * m * a->B + m * m * a->A;
    r.m = (float)m;
    r.e = (float)pos0(e);
    double L = lnv(m);
    r.el = (float)pos0(a->LC - 2 * L * a->LB + L * L * a->A);
    r.lb = (float)(a->A > 0 ? a->LB / a->A : L);
    r.len = val_len(r.m);
    return r;
}

/* The split metric of a cell sampled at 2^rank points (see tt_mnode.sv): the weighted
 * variance estimate W·var or, where larger, the log one lk·W·lvar (a tail of 10⁻³ next to
 * a zero edge varies little in f but much in ln(f + ε)), or −1 where the cell may not
 * split whatever the threshold (at max_lg, constant, or from uni_lg on without a peak's
 * spread). */
static float split_metric(const tt_master *ms, int level, double W, double m, double var,
                          double spread, double lvar)
{
    if (level >= ms->max_lg || !(var > 1e-14 * m * m))
        return -1;
    if (level >= ms->uni_lg && !(spread > 0.35 * (fabs(m) + ms->ss_abs)))
        return -1;
    return (float)fmax(W * var, ms->lk * W * lvar);
}

/* Build the subtree of cell (level, ix) in w's pool; returns its node, *a its aggregate.
 * self: the cell is its own σ-partner (TT4 reciprocal). */
static tt_mnode build(worker *w, int level, const uint32_t *ix, int self, agg *a)
{
    tt_master *ms = w->ms;
    int R = ms->rank, nk = 1 << R;
    /* 2^−level (level ≤ 12) and its powers: exact, as ldexp and pow gave them */
    double wd = 1.0 / (double)(1u << level), lo[4], vol = wd * wd * wd * (R == 4 ? wd : 1);
    for (int d = 0; d < R; d++)
        lo[d] = ix[d] * wd;
    double W = vol * weight_at(&ms->fn, &w->wm, level, ix, lo, wd);
    double m = 0, var = 0, spread = 0, lm = 0, lvar = 0;
    float sv = INFINITY; /* above min_lg: always split */
    if (level >= ms->min_lg) {
        m = sample_cell(w, lo, wd, 2, &var, &spread, &lm, &lvar);
        sv = split_metric(ms, level, W, m, var, spread, lvar);
    }
    int split = level < ms->max_lg && (level < ms->min_lg || (double)sv > ms->thr);
    if (split && ms->node_cap) { /* the memory bound (levels above min_lg split anyway) */
        size_t had = atomic_fetch_add(&w->sh->nodes, (size_t)nk);
        if (had + (size_t)nk > ms->node_cap && level >= ms->min_lg) {
            atomic_fetch_sub(&w->sh->nodes, (size_t)nk);
            split = 0;
            w->capped = 1;
        }
    }
    if (!split) {
        if (spread > 0.35 * (fabs(m) + ms->ss_abs)) {
            if (R == 3) {
                m = sample_cell(w, lo, wd, 4, &var, &spread, &lm, &lvar);
            } else { /* 3^4 points; 4^4 where that still moves the 2^4 mean by > 3 % */
                double m3 = sample_cell(w, lo, wd, 3, &var, &spread, &lm, &lvar);
                m = fabs(m3 - m) > 0.03 * fabs(m3) + 0.02 * ms->ss_abs
                        ? sample_cell(w, lo, wd, 4, &var, &spread, &lm, &lvar)
                        : m3;
            }
        }
        if (m < 0)
            m = 0;
        m = keep_digits(ms->digits, m);
        double dl = lm - lnv((double)(float)m);
        tt_mnode r = {.kid = -1,
                      .mir = -1,
                      .m = (float)m,
                      .e = (float)(W * var),
                      .sv = sv,
                      .lb = (float)lm,
                      .el = (float)(W * (lvar + dl * dl)),
                      .level = (uint8_t)level};
        r.len = val_len(r.m);
        leaf_agg(a, vol, W, &r);
        return r;
    }
    size_t k0;
    if (pool_add(w, (size_t)nk, &k0)) {
        w->fail = 1;
        memset(a, 0, sizeof *a);
        tt_mnode r = {.kid = -1, .mir = -1, .level = (uint8_t)level};
        return r;
    }
    agg sum = {0};
    agg ca[16];
    for (int c = 0; c < nk; c++) {
        uint32_t cx[4];
        for (int d = 0; d < R; d++)
            cx[d] = 2 * ix[d] + ((c >> d) & 1);
        int sc = self ? sigma_child(c) : c;
        tt_mnode r;
        if (sc < c) { /* the mirror of an already built sibling */
            r = w->nd[k0 + (size_t)sc];
            r.mir = (int32_t)(k0 + (size_t)sc);
            ca[c] = ca[sc];
        } else {
            r = build(w, level + 1, cx, self && sc == c, &ca[c]);
        }
        w->nd[k0 + (size_t)c] = r;
        agg_add(&sum, &ca[c]);
    }
    *a = sum;
    tt_mnode b = branch_node(ms->digits, (int32_t)k0, level, &sum);
    b.sv = sv;
    return b;
}

static void *work(void *arg)
{
    worker *w = arg;
    shared *sh = w->sh;
    for (;;) {
        pthread_mutex_lock(&sh->mu);
        size_t k = sh->next < sh->nitems ? sh->next++ : sh->nitems;
        pthread_mutex_unlock(&sh->mu);
        if (k >= sh->nitems || w->fail)
            break;
        item *it = &sh->items[k];
        it->worker = w->id;
        it->res = build(w, it->level, it->ix, it->self, &it->a);
        pthread_mutex_lock(&sh->mu);
        sh->done++;
        if (sh->progress)
            sh->progress(sh->pctx, (double)sh->done / (double)sh->nitems);
        pthread_mutex_unlock(&sh->mu);
    }
    return NULL;
}

/* The top levels, laid out in ms->nd by the calling thread: branches down to level ls,
 * whose cells become items (mirrors of partner cells are noted, filled after). */
typedef struct top {
    tt_master *ms;
    int ls;
    item *items;
    size_t nitems, capitems;
    int fail;
} top;

static int top_add(tt_master *ms, size_t n, size_t *first)
{
    if (ms->n + n > ms->cap) {
        size_t cap = ms->cap ? ms->cap * 2 : 256;
        while (cap < ms->n + n)
            cap *= 2;
        tt_mnode *nd = realloc(ms->nd, cap * sizeof *nd);
        if (!nd)
            return GN_ENOMEM;
        ms->nd = nd;
        ms->cap = cap;
    }
    *first = ms->n;
    ms->n += n;
    return 0;
}

/* Append a work item for node (its level, grid index and mirror flag) to tp's list.
 * Returns 1, or 0 with tp->fail set when the list cannot grow. */
static int push_item(top *tp, int level, const uint32_t *ix, int self, size_t node)
{
    if (tp->nitems == tp->capitems) {
        size_t cap = tp->capitems ? 2 * tp->capitems : 256;
        item *it = realloc(tp->items, cap * sizeof *it);
        if (!it) {
            tp->fail = 1;
            return 0;
        }
        tp->items = it;
        tp->capitems = cap;
    }
    item *it = &tp->items[tp->nitems++];
    memset(it, 0, sizeof *it);
    it->level = level;
    it->self = self;
    memcpy(it->ix, ix, sizeof it->ix);
    it->node = node;
    return 1;
}

static void top_layout(top *tp, size_t node, int level, const uint32_t *ix, int self)
{
    tt_master *ms = tp->ms;
    int R = ms->rank, nk = 1 << R;
    if (level == tp->ls) {
        if (push_item(tp, level, ix, self, node))
            ms->nd[node].kid = -3; /* filled by an item */
        return;
    }
    size_t k0;
    if (top_add(ms, (size_t)nk, &k0)) {
        tp->fail = 1;
        return;
    }
    ms->nd[node].kid = (int32_t)k0;
    for (int c = 0; c < nk; c++) {
        tt_mnode *r = &ms->nd[k0 + (size_t)c];
        r->kid = -1;
        r->mir = -1;
        r->m = 0;
        r->e = 0;
        r->sv = -1;
        r->m2 = 0; /* TT3's unused half keeps these; recompute sets the others' */
        r->e2 = 0;
        r->lb = 0;
        r->el = 0;
        r->len = 1;
        r->len2 = 1;
        r->level = (uint8_t)(level + 1);
        if (R == 3 && level == 0 && (c & 1))
            continue; /* TT3: the unused upper half of dimension 0, "{ 0 }" */
        int sc = self ? sigma_child(c) : c;
        if (sc < c) {
            r->mir = (int32_t)(k0 + (size_t)sc);
            continue;
        }
        uint32_t cx[4] = {0};
        for (int d = 0; d < R; d++)
            cx[d] = 2 * ix[d] + ((c >> d) & 1);
        top_layout(tp, k0 + (size_t)c, level + 1, cx, self && sc == c);
        if (tp->fail)
            return;
    }
}

/* The alternative of node r with one digit fewer (TT4 keeping ≥ 3 digits, where it is
 * within 1 % of m; TT3, TT4 at 2 digits, values without that digit, and others: the value
 * itself): m2, its length and the collapse error with it (aggregate a). */
static void set_alt(int rank, int dig, tt_mnode *r, const agg *a)
{
    r->m2 = r->m;
    r->e2 = r->e;
    r->len2 = r->len;
    if (rank != 4 || dig < 3 || !(r->m > 0))
        return;
    float m2 = gn_tt_round_gf(r->m, dig - 1); /* = strtof of snprintf "%.{dig-1}g" */
    if (m2 == r->m || fabs(m2 - r->m) > 0.01 * r->m)
        return; /* within 1 %: a cell's value stays its mean to a few per cent */
    double m = m2;
    r->m2 = m2;
    r->e2 = (float)pos0(a->C - 2 * m * a->B + m * m * a->A);
    r->len2 = val_len(m2);
}

/* Aggregates of the subtree of non-mirror node n (cell level, ix), recomputed from the
 * leaves up: branches get their m and e from their children, mirror children copy their
 * partner (an earlier sibling). The same sums in the same order as build(), so the values
 * do not depend on whether the master was built at once or refined. */
static agg recompute(tt_master *ms, wmemo *wm, size_t n, int level, const uint32_t *ix)
{
    int R = ms->rank, nk = 1 << R;
    agg sum = {0}, ca[16];
    if (ms->nd[n].kid < 0) {
        double wd = 1.0 / (double)(1u << level), lo[4], vol = wd * wd * wd * (R == 4 ? wd : 1);
        for (int d = 0; d < R; d++)
            lo[d] = ix[d] * wd;
        leaf_agg(&sum, vol, vol * weight_at(&ms->fn, wm, level, ix, lo, wd), &ms->nd[n]);
        set_alt(R, ms->digits, &ms->nd[n], &sum);
        return sum;
    }
    size_t k0 = (size_t)ms->nd[n].kid;
    for (int c = 0; c < nk; c++) {
        tt_mnode *r = &ms->nd[k0 + (size_t)c];
        if (r->mir >= 0) {
            size_t p = (size_t)r->mir;
            ca[c] = ca[p - k0];
            tt_mnode cp = ms->nd[p];
            cp.mir = r->mir;
            *r = cp;
        } else if (R == 3 && level == 0 && (c & 1)) {
            memset(&ca[c], 0, sizeof ca[c]);
            ca[c].V = 0.125; /* zero-valued, never queried */
        } else {
            uint32_t cx[4] = {0};
            for (int d = 0; d < R; d++)
                cx[d] = 2 * ix[d] + ((c >> d) & 1);
            ca[c] = recompute(ms, wm, k0 + (size_t)c, level + 1, cx);
        }
        agg_add(&sum, &ca[c]);
    }
    float sv = ms->nd[n].sv;
    ms->nd[n] = branch_node(ms->digits, (int32_t)k0, level, &sum);
    ms->nd[n].sv = sv;
    set_alt(R, ms->digits, &ms->nd[n], &sum);
    return sum;
}

/* Build the items' subtrees over nthreads workers and splice them into ms->nd: each
 * item's node is replaced by its subtree's root. 0 or GN_ENOMEM. */
static int run_items(tt_master *ms, item *items, size_t nitems, int nthreads,
                     void (*progress)(void *, double), void *pctx)
{
    int R = ms->rank, rc = 0;
    if (nthreads < 1)
        nthreads = 1;
    worker *ws = calloc((size_t)nthreads, sizeof *ws);
    shared sh = {.items = items, .nitems = nitems, .progress = progress, .pctx = pctx};
    atomic_init(&sh.nodes, ms->n);
    pthread_mutex_init(&sh.mu, NULL);
    pthread_t *th = calloc((size_t)nthreads, sizeof *th);
    size_t nbuf = (size_t)1 << (2 * R); /* 4^rank samples at most */
    size_t *base = calloc((size_t)nthreads, sizeof *base);
    if (!ws || !th || !base) {
        rc = GN_ENOMEM;
        goto out;
    }
    for (int k = 0; k < nthreads; k++) {
        ws[k].ms = ms;
        ws[k].sh = &sh;
        ws[k].id = k;
        ws[k].x = malloc(nbuf * (size_t)R * sizeof(double));
        ws[k].v = malloc(nbuf * sizeof(double));
        if (!ws[k].x || !ws[k].v)
            rc = GN_ENOMEM;
    }
    if (rc)
        goto out;
    for (int k = 1; k < nthreads; k++)
        if (pthread_create(&th[k], NULL, work, &ws[k]) != 0)
            ws[k].fail = 2; /* not started: the others take its share */
    work(&ws[0]);
    for (int k = 1; k < nthreads; k++)
        if (ws[k].fail != 2)
            pthread_join(th[k], NULL);
    size_t total = ms->n, bufb = 0, poolb = 0;
    for (int k = 0; k < nthreads; k++) {
        if (ws[k].fail == 1)
            rc = GN_ENOMEM;
        total += ws[k].n;
        ms->evals += ws[k].evals;
        ms->capped |= ws[k].capped;
        bufb += nbuf * (size_t)(R + 1) * sizeof(double);
        poolb += ws[k].cap * sizeof(tt_mnode);
    }
    if (rc)
        goto out;
    /* peak: the pools while the spliced array is allocated */
    size_t wb = poolb + bufb + total * sizeof(tt_mnode) + ms->cap * sizeof(tt_mnode);
    ms->work_bytes = wb > ms->work_bytes ? wb : ms->work_bytes;
    if (total > ms->cap) {
        tt_mnode *nd = realloc(ms->nd, total * sizeof *nd);
        if (!nd) {
            rc = GN_ENOMEM;
            goto out;
        }
        ms->nd = nd;
        ms->cap = total;
    }
    for (int k = 0; k < nthreads; k++) {
        base[k] = ms->n;
        for (size_t j = 0; j < ws[k].n; j++) {
            tt_mnode r = ws[k].nd[j];
            if (r.kid >= 0)
                r.kid += (int32_t)base[k];
            if (r.mir >= 0)
                r.mir += (int32_t)base[k];
            ms->nd[ms->n++] = r;
        }
        free(ws[k].nd);
        ws[k].nd = NULL;
        ws[k].n = ws[k].cap = 0;
    }
    for (size_t j = 0; j < nitems; j++) {
        tt_mnode r = items[j].res;
        if (r.kid >= 0)
            r.kid += (int32_t)base[items[j].worker];
        ms->nd[items[j].node] = r;
    }
out:
    if (ws)
        for (int k = 0; k < nthreads; k++) {
            free(ws[k].nd);
            free(ws[k].x);
            free(ws[k].v);
        }
    free(ws);
    free(th);
    free(base);
    pthread_mutex_destroy(&sh.mu);
    return rc;
}

int tt_master_build(tt_master *ms, int nthreads, void (*progress)(void *, double), void *pctx)
{
    int R = ms->rank;
    ms->n = 0;
    ms->work_bytes = 0;
    size_t root;
    if (top_add(ms, 1, &root))
        return GN_ENOMEM;
    ms->nd[0] = (tt_mnode){.kid = -1, .mir = -1, .sv = -1, .len = 1};
    top tp = {.ms = ms, .ls = ms->min_lg < (R == 3 ? 3 : 2) ? ms->min_lg : (R == 3 ? 3 : 2)};
    if (R == 3 && tp.ls < 1)
        tp.ls = 1; /* the TT3 root is always a branch */
    uint32_t ix0[4] = {0};
    top_layout(&tp, 0, 0, ix0, ms->fn.recip && R == 4);
    int rc = tp.fail ? GN_ENOMEM : run_items(ms, tp.items, tp.nitems, nthreads, progress, pctx);
    free(tp.items);
    if (rc)
        return rc;
    wmemo wm = {0};
    ms->qtot = recompute(ms, &wm, 0, 0, ix0).C;
    return 0;
}

/* The leaves of the subtree of non-mirror node n that split at ms->thr, as items. */
static void collect(top *tp, size_t n, int level, const uint32_t *ix, int self)
{
    tt_master *ms = tp->ms;
    const tt_mnode *r = &ms->nd[n];
    int R = ms->rank, nk = 1 << R;
    if (r->kid < 0) {
        if (level >= ms->max_lg || !((double)r->sv > ms->thr))
            return;
        push_item(tp, level, ix, self, n);
        return;
    }
    size_t k0 = (size_t)r->kid;
    for (int c = 0; c < nk && !tp->fail; c++) {
        if (ms->nd[k0 + (size_t)c].mir >= 0)
            continue; /* follows its partner */
        int sc = self ? sigma_child(c) : c;
        uint32_t cx[4] = {0};
        for (int d = 0; d < R; d++)
            cx[d] = 2 * ix[d] + ((c >> d) & 1);
        collect(tp, k0 + (size_t)c, level + 1, cx, self && sc == c);
    }
}

int tt_master_refine(tt_master *ms, double thr, int nthreads, void (*progress)(void *, double),
                     void *pctx)
{
    ms->thr = thr;
    top tp = {.ms = ms};
    uint32_t ix0[4] = {0};
    collect(&tp, 0, 0, ix0, ms->fn.recip && ms->rank == 4);
    int rc = tp.fail ? GN_ENOMEM : run_items(ms, tp.items, tp.nitems, nthreads, progress, pctx);
    free(tp.items);
    if (rc)
        return rc;
    wmemo wm = {0};
    ms->qtot = recompute(ms, &wm, 0, 0, ix0).C;
    return 0;
}

void tt_master_free(tt_master *ms)
{
    free(ms->nd);
    ms->nd = NULL;
    ms->n = ms->cap = 0;
}
