/* srccache.c — an isotropic source tabulated once as slices at incident θ every step
 * degrees (both sides as asked), then evaluated by rotating o into each slice's azimuth
 * and blending the two slices that bracket θi linearly. The WKB14 interpolant costs
 * ~0.2 ms per pair (a displacement interpolation) or ~3 ms per slice between measured
 * incidences; the tree builder asks for millions of pairs in both argument orders, so it
 * reads this cache instead. With a table resolution each node's slice is tabulated at the
 * centres of res × res Shirley–Chiu cells per out hemisphere in the equal-area layout
 * (GN_TAB_EQUAL_AREA: the disk point o's (x, y)/√(1 + |z|); 256 gives cells of ≈ 0.7° at
 * the pole and ≈ 0.9° at the rim, where the projected layout's span ≈ 4° of θo at 83° and
 * a grazing peak read from them read 10 % high: walter-iso TT3 R as built 0.139 → 0.110)
 * and read bilinearly, the slice then
 * released; an interpolant's source is tabulated by gn_interp_src_table_map (its forward
 * values, each lobe scattered onto the cells it reaches), any other source by slice_eval
 * at every cell. Without one the slices are kept and evaluated.
 *
 * Reciprocity: reflection (i, o on one side) is read as
 * (c(i)·T(i→o) + c(o)·T(o→i)) / (c(i) + c(o)) — the forward table at θi looked up at o and
 * the one at θo looked up at i, c the source's confidence (gn_interp_src_conf; 1 for other
 * sources: the plain mean) tabulated every 0.05° of θ — it peaks 1° wide at the measured
 * incidences, so a lerp between the slice nodes would misweigh the terms. Both terms'
 * square positions come from one relative azimuth (the dot and cross products of i's and
 * o's (x, y), mapped with one polynomial atan: atan_yx, no libm), and the tables are kept
 * in 4 × 4-cell tiles with the nodes interleaved (one huge-page block per side), so the
 * two nodes a read blends share a cache-line pair. The same two terms come in either
 * argument order, bit for bit, so it is bitwise reciprocal; for the interpolant it is
 * gn_interp_eval's symmetrisation, from the tables. Transmission is T(i→o) only. The
 * slices are built on nthreads threads; their slice_eval must be read-only (the
 * interpolant's and gn_walter_src's are). */
#include "internal.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#define DEG (M_PI / 180.0)

struct gn_src_cache {
    gn_bsdf_src src; /* the tabulated source */
    double step;     /* radians */
    int n;           /* nodes per side: θ_k = k·step, k < n (the last at 90° − 1e-6) */
    void **sl[2];    /* slices per side (0 front, 1 back); NULL side: not tabulated */
    int res;         /* > 0: each slice tabulated on res × res Shirley–Chiu cell centres per
                        out hemisphere, then released */
    float *blk[2];   /* per side, all its nodes' tables (o front, then o back) in 4 × 4-cell
                        tiles, node-interleaved (tile_index): a bilinear read mostly falls in
                        one 64-byte tile, and the two nodes it blends sit side by side;
                        huge pages asked for (the lookups jump about 47 MB) */
    size_t blk_bytes;
    int ntile;       /* tiles per side of a hemisphere: ⌈res / 4⌉ */
    float *zc[2];    /* per layout (GN_TAB_PROJECTED, GN_TAB_EQUAL_AREA: the hemisphere
                        on the node's side is equal-area, the other projected), res² cell
                        centres' |cos θo|: the tables hold f·|cos θo| (projected,
                        bounded at the rim), a read divides by the looked-up o's |cos θo| —
                        f itself grows like 1/cos θo toward the horizon, where a cell spans
                        ~4° of θo and a bilinear read of f overshoots a grazing peak */
    double zrim;     /* |cos θo| of the projected layout's outer ring of cell centres (see
                        terms: a transmission read beyond it divides by this) */
    double *conf[2]; /* conf[side][j]: the source's confidence at θ = j·CONF_STEP, j ≤ NCONF
                        (1: none given), finer than the nodes: it peaks 1° wide at the
                        measured incidences */
};

#define CONF_STEP (0.05 * DEG)
#define NCONF 1800 /* 90° / CONF_STEP */

/* Where the value of node k at cell (a, b) of hemisphere h lives in a side's block. */
static size_t tile_index(const gn_src_cache *c, int h, int a, int b, int k)
{
    size_t t = ((size_t)h * c->ntile + (size_t)(a >> 2)) * c->ntile + (size_t)(b >> 2);
    return (t * c->n + (size_t)k) * 16 + (size_t)((a & 3) * 4 + (b & 3));
}

/* The table layout of out hemisphere h for incidence on side: equal-area on its own side
 * (reflection), projected on the other (GN_TAB_EA_REFL). */
static int hlayout(int side, int h)
{
    return h == side ? GN_TAB_EQUAL_AREA : GN_TAB_PROJECTED;
}

/* Node k's row-major table t (2·res² values) into side's block. */
static void tile_store(gn_src_cache *c, int side, int k, const float *t)
{
    int r = c->res;
    for (int h = 0; h < 2; h++) {
        const float *zc = c->zc[hlayout(side, h)];
        for (int a = 0; a < r; a++)
            for (int b = 0; b < r; b++)
                c->blk[side][tile_index(c, h, a, b, k)] =
                    t[((size_t)h * r + a) * r + b] * zc[(size_t)a * r + b];
    }
}

typedef struct job {
    gn_src_cache *c;
    int side, next, fail;
    pthread_mutex_t lock;
} job;

static double node_theta(const gn_src_cache *c, int k)
{
    double t = k * c->step;
    return t > M_PI / 2 - 1e-6 ? M_PI / 2 - 1e-6 : t;
}

static void *worker(void *p)
{
    job *j = p;
    /* a node's row-major table before tile_store */
    float *tb =
        j->c->res > 0 ? malloc(2 * (size_t)j->c->res * (size_t)j->c->res * sizeof *tb) : NULL;
    if (j->c->res > 0 && !tb) {
        pthread_mutex_lock(&j->lock);
        j->fail = 1;
        j->next = j->c->n; /* the others stop too */
        pthread_mutex_unlock(&j->lock);
        return NULL;
    }
    for (;;) {
        pthread_mutex_lock(&j->lock);
        int k = j->next++;
        pthread_mutex_unlock(&j->lock);
        if (k >= j->c->n) {
            free(tb);
            return NULL;
        }
        double t = node_theta(j->c, k);
        double i[3] = {sin(t), 0, j->side ? -cos(t) : cos(t)};
        gn_src_cache *c = j->c;
        if (c->res > 0) { /* an interpolant's source: its own tabulation */
            int rc = gn_interp_src_table_map(&c->src, i, c->res, GN_TAB_EA_REFL, tb);
            if (rc != GN_EINVAL) {
                if (rc) {
                    pthread_mutex_lock(&j->lock);
                    j->fail = 1;
                    pthread_mutex_unlock(&j->lock);
                } else {
                    tile_store(c, j->side, k, tb);
                }
                continue;
            }
        }
        void *s = c->src.slice_new(c->src.ctx, i);
        if (!s) {
            pthread_mutex_lock(&j->lock);
            j->fail = 1;
            pthread_mutex_unlock(&j->lock);
        }
        c->sl[j->side][k] = s;
        if (s && c->res > 0) {
            int r = c->res;
            float *t = tb;
            {
                for (int h = 0; h < 2; h++)
                    for (int a = 0; a < r; a++)
                        for (int b = 0; b < r; b++) {
                            double o[3];
                            gn_interp_table_cell(hlayout(j->side, h), r, a, b, o);
                            o[2] = h ? -o[2] : o[2];
                            t[((size_t)h * r + a) * r + b] = (float)c->src.slice_eval(s, o);
                        }
            }
            tile_store(c, j->side, k, t);
            c->src.slice_free(s);
            c->sl[j->side][k] = NULL;
        }
    }
}

int gn_src_cache_new(const gn_bsdf_src *src, double step_deg, int table_res, unsigned sides,
                     int nthreads, gn_src_cache **out, gn_err *e)
{
    *out = NULL;
    if (!src->slice_new || !(step_deg > 0 && step_deg <= 10) || !(sides & 3u))
        return gn_err_set(e, GN_EINVAL,
                          "source cache: needs a source with slices, a step in "
                          "(0, 10] degrees and a side");
    gn_src_cache *c = calloc(1, sizeof *c);
    if (!c)
        return gn_err_set(e, GN_ENOMEM, "source cache: out of memory");
    c->src = *src;
    c->step = step_deg * DEG;
    c->n = (int)ceil(90.0 / step_deg) + 1;
    c->res = table_res > 0 ? table_res : 0;
    if (c->res) {
        double d[2];
        gn_sc_square_to_disk(0.5 / c->res, 0.5, d); /* a ring centre on the projected layout */
        c->zrim = sqrt(fmax(0, 1 - d[0] * d[0] - d[1] * d[1]));
    }
    if (nthreads <= 0)
        nthreads = 2;
    if (nthreads > 8)
        nthreads = 8;
    int rc = 0;
    for (int m = 0; m < 2 && c->res > 0 && !rc; m++) {
        if (!(c->zc[m] = malloc((size_t)c->res * (size_t)c->res * sizeof *c->zc[m]))) {
            rc = gn_err_set(e, GN_ENOMEM, "source cache: out of memory");
            break;
        }
        for (int a = 0; a < c->res; a++)
            for (int b = 0; b < c->res; b++) {
                double d[3];
                gn_interp_table_cell(m, c->res, a, b, d);
                c->zc[m][(size_t)a * c->res + b] = (float)d[2];
            }
    }
    for (int side = 0; side < 2 && !rc; side++) {
        if (!(sides & (1u << side)))
            continue;
        if (!(c->sl[side] = calloc((size_t)c->n, sizeof *c->sl[side])) ||
            !(c->conf[side] = malloc((NCONF + 1) * sizeof *c->conf[side]))) {
            rc = gn_err_set(e, GN_ENOMEM, "source cache: out of memory");
            break;
        }
        if (c->res > 0) {
            size_t hp = (size_t)2 << 20;
            c->ntile = (c->res + 3) / 4;
            size_t b = 2 * (size_t)c->ntile * (size_t)c->ntile * 16 * sizeof(float);
            c->blk_bytes = (b * (size_t)c->n + hp - 1) / hp * hp;
            if (!(c->blk[side] = aligned_alloc(hp, c->blk_bytes))) {
                rc = gn_err_set(e, GN_ENOMEM, "source cache: out of memory");
                break;
            }
#ifdef MADV_HUGEPAGE
            madvise(c->blk[side], c->blk_bytes, MADV_HUGEPAGE); /* a hint: fine if refused */
#endif
        }
        for (int k = 0; k <= NCONF; k++) {
            double t = fmin(k * CONF_STEP, M_PI / 2 - 1e-6);
            double i[3] = {sin(t), 0, side ? -cos(t) : cos(t)};
            if (gn_interp_src_conf(&c->src, i, &c->conf[side][k]))
                c->conf[side][k] = 1;
        }
        job j = {c, side, 0, 0, PTHREAD_MUTEX_INITIALIZER};
        gn_post_team(nthreads, worker, &j);
        pthread_mutex_destroy(&j.lock);
        if (j.fail)
            rc = gn_err_set(e, GN_ENOMEM, "source cache: a slice could not be made");
    }
    if (rc) {
        gn_src_cache_free(c);
        return rc;
    }
    *out = c;
    return 0;
}

void gn_src_cache_free(gn_src_cache *c)
{
    if (!c)
        return;
    for (int side = 0; side < 2; side++) {
        if (!c->sl[side])
            continue;
        for (int k = 0; k < c->n; k++)
            if (c->sl[side][k])
                c->src.slice_free(c->sl[side][k]);
        free(c->sl[side]);
        free(c->blk[side]);
        free(c->conf[side]);
    }
    free(c->zc[0]);
    free(c->zc[1]);
    free(c);
}

/* (the reads below are inlined into the evaluators: they are most of a tree build's
 * sampling, and calls between them cost a sixth of it) */
#define CACHE_INLINE static inline __attribute__((always_inline))

/* atan(y/x) for 0 ≤ y ≤ x, x > 0, without libm and with one division: above
 * tan(π/12), atan(y/x) = π/6 + atan u with u = (√3·y − x)/(y + √3·x) ∈ [−tan(π/12),
 * tan(π/12)]; then the odd Taylor series to u¹³, whose remainder is below |u|¹⁵/15 < 3e-10
 * rad (a 512-cell table's cell is 4e-3). */
CACHE_INLINE double atan_yx(double y, double x)
{
    double base = 0, t;
    if (y > 0.26794919243112270 * x) {
        t = (1.7320508075688772 * y - x) / (y + 1.7320508075688772 * x);
        base = M_PI / 6;
    } else {
        t = y / x;
    }
    double u2 = t * t, u4 = u2 * u2;
    /* 1 − u²/3 + u⁴/5 − u⁶/7 + u⁸/9 − u¹⁰/11 + u¹²/13 in pairs (a shorter chain) */
    double p = (1 - u2 * (1.0 / 3)) + u4 * ((1.0 / 5 - u2 * (1.0 / 7)) +
                                            u4 * ((1.0 / 9 - u2 * (1.0 / 11)) + u4 * (1.0 / 13)));
    return base + t * p;
}

/* The polar angle of (r, z), r ≥ 0, z ≥ 0, not both 0: atan2(r, z) by atan_yx. */
CACHE_INLINE double polar(double r, double z)
{
    return r <= z ? atan_yx(r, z) : M_PI / 2 - atan_yx(z, r);
}

/* gn_sc_disk_to_square (bsdf/sc.c: the same regions, signs and guard factor) at unit
 * radius, for the azimuth of (d, s) ≠ (0, 0) (any positive scale): the square point
 * (a, b) ∈ [−1, 1]² of the disk's rim there, with atan_yx for libm's atan (to within 3e-10
 * of it). The point at radius ρ is ρ·(a, b), and the point at the mirrored azimuth
 * (d, −s) is (a, −b), bit for bit but for b's sign when b = 0. */
CACHE_INLINE void square_dir(double d, double s, double ab[2])
{
    double ad = fabs(d), as = fabs(s);
    if (ad > as) {
        ab[0] = d > 0 ? 1 : -1;
        ab[1] = (s >= 0 ? 1 : -1) * (atan_yx(as, ad) * (4 / M_PI));
    } else {
        ab[1] = s > 0 ? 1 : -1;
        ab[0] = (d >= 0 ? 1 : -1) * (atan_yx(ad, as) * (4 / M_PI));
    }
}

/* A query prepared for one direction: side, bracketing nodes, weight, θ, the length ρ of
 * its (x, y) (sin θ for a unit vector), the rotation that brings its azimuth to 0 (the
 * untabulated path only: unset with tables). */
typedef struct cslice {
    const gn_src_cache *c;
    int side, k;
    double w, cs, sn;
    double th;  /* θ, radians */
    double rho; /* √(x² + y²) */
    double rq;  /* its radius in an equal-area table: ρ/√(1 + |z|) */
} cslice;

CACHE_INLINE int prepare(const gn_src_cache *c, const double i[3], cslice *q)
{
    q->c = c;
    q->side = i[2] < 0;
    if (!c->sl[q->side] || i[2] == 0)
        return -1;
    double r = sqrt(i[0] * i[0] + i[1] * i[1]); /* unit vectors: no hypot's care */
    double t = polar(r, fabs(i[2]));
    q->th = t;
    q->rho = r;
    q->rq = r / sqrt(1 + fabs(i[2]));
    if (c->res <= 0) { /* the azimuth's rotation: only the untabulated path turns o */
        q->cs = r > 0 ? i[0] / r : 1;
        q->sn = r > 0 ? i[1] / r : 0;
    }
    double x = t / c->step;
    int k = (int)x; /* = ⌊x⌋: x ≥ 0 */
    if (k >= c->n - 1) {
        k = c->n - 2;
        x = k + 1;
    }
    q->k = k;
    q->w = x - k;
    return 0;
}

/* A bilinear read's position in hemisphere h at the square position (u, v): the block
 * offsets of its four corners for node 0 (node k: + 16·k) and the weights along a and b.
 * Both bracketing nodes are read at the same position, so it is computed once. */
typedef struct tpos {
    size_t off[4]; /* (a, b), (a, b + 1), (a + 1, b), (a + 1, b + 1) */
    double fx, fy;
} tpos;

CACHE_INLINE tpos table_pos(const gn_src_cache *c, int h, double u, double v)
{
    int r = c->res;
    double x = u * r - 0.5, y = v * r - 0.5;
    x = x < 0 ? 0 : x > r - 1 ? r - 1 : x;
    y = y < 0 ? 0 : y > r - 1 ? r - 1 : y;
    int a = (int)x, b = (int)y;
    if (a > r - 2)
        a = r - 2;
    if (b > r - 2)
        b = r - 2;
    /* tile_index of (a, b) and its neighbours: + 1 (b) or + 4 (a) within a tile, else the
     * next tile's first column (b) or row (a): + n·16 (b) or + ntile·n·16 (a) less the
     * step back across the tile */
    size_t o = tile_index(c, h, a, b, 0), tn = 16 * (size_t)c->n;
    size_t db = (b & 3) < 3 ? 1 : tn - 3, da = (a & 3) < 3 ? 4 : (size_t)c->ntile * tn - 12;
    tpos p = {{o, o + db, o + da, o + da + db}, x - a, y - b};
    return p;
}

/* Bilinear read of a node's values t (its block + 16·k) at a prepared position. */
CACHE_INLINE double table_at(const float *t, const tpos *q)
{
    double fx = q->fx, fy = q->fy;
    return (1 - fx) * ((1 - fy) * t[q->off[0]] + fy * t[q->off[1]]) +
           fx * ((1 - fy) * t[q->off[2]] + fy * t[q->off[3]]);
}

/* The node pair of q read at the square position sq of hemisphere h, blended. */
CACHE_INLINE double node_pair(const cslice *q, int h, const double sq[2])
{
    const gn_src_cache *c = q->c;
    tpos p = table_pos(c, h, sq[0], sq[1]);
    const float *t = c->blk[q->side] + 16 * (size_t)q->k;
    double a = q->w < 1 ? table_at(t, &p) : 0;
    double b = q->w > 0 ? table_at(t + 16, &p) : 0;
    return (1 - q->w) * a + q->w * b;
}

/* The untabulated path: the slices of q's node pair at o turned by −φ. */
static double blend_slices(const cslice *q, const double o[3])
{
    double v[3] = {q->cs * o[0] + q->sn * o[1], -q->sn * o[0] + q->cs * o[1], o[2]};
    const gn_src_cache *c = q->c;
    double a = q->w < 1 ? c->src.slice_eval(c->sl[q->side][q->k], v) : 0;
    double b = q->w > 0 ? c->src.slice_eval(c->sl[q->side][q->k + 1], v) : 0;
    return (1 - q->w) * a + q->w * b;
}

/* The confidence at a prepared incidence: the fine table's, linearly between its
 * entries (a function of θi alone, so the same value in either argument order). */
CACHE_INLINE double conf_at(const cslice *q)
{
    const double *w = q->c->conf[q->side];
    double x = q->th / CONF_STEP;
    int j = (int)x;
    if (j >= NCONF)
        return w[NCONF];
    double f = x - j;
    return (1 - f) * w[j] + f * w[j + 1];
}

/* The terms of a pair (a, b) prepared as qa, qb (NULL: a's side or b's not tabulated, or
 * grazing: that term is 0): *fab = T(a→b), the table of a's nodes read at b turned by −φa,
 * and, when fba is not NULL, *fba = T(b→a). In the tables, the relative azimuth of b in a's
 * frame comes from the cross and dot products of their (x, y): the same products, the
 * cross negated, when a and b swap, so T(b→a) here is bitwise T(b→a) computed with b first
 * (square_dir's mirror) — the sums are reciprocal bit for bit — and one atan serves both
 * terms. A direction at the pole (ρ = 0) reads the other's own azimuth. */
CACHE_INLINE void terms(const cslice *qa, const double a[3], const cslice *qb, const double b[3],
                        double *fab, double *fba)
{
    *fab = 0;
    if (fba)
        *fba = 0;
    const cslice *q = qa ? qa : qb;
    if (!q)
        return;
    const gn_src_cache *c = q->c;
    if (c->res <= 0) { /* kept slices, each evaluated at the turned direction */
        if (qa)
            *fab = blend_slices(qa, b);
        if (fba && qb)
            *fba = blend_slices(qb, a);
        return;
    }
    double ra = qa ? qa->rho : sqrt(a[0] * a[0] + a[1] * a[1]);
    double rb = qb ? qb->rho : sqrt(b[0] * b[0] + b[1] * b[1]);
    double d, s;
    if (ra == 0 && rb == 0)
        d = 1, s = 0;
    else if (ra == 0) /* T(a→b) at b's own azimuth; T(b→a) at the centre */
        d = b[0], s = b[1];
    else if (rb == 0) /* T(b→a) at a's own azimuth (mirrored below); T(a→b) at the centre */
        d = a[0], s = -a[1];
    else
        d = a[0] * b[0] + a[1] * b[1], s = a[0] * b[1] - a[1] * b[0];
    double ab[2];
    square_dir(d, s, ab);
    const double g = 0.5 / 0.9999999999999;
    /* the read direction's radius in the table's layout: equal-area on the node's own
     * side (reflection: a and b on one side), projected across (transmission) */
    int refl = (a[2] < 0) == (b[2] < 0);
    double qra = !refl ? ra : qa ? qa->rq : ra / sqrt(1 + fabs(a[2]));
    double qrb = !refl ? rb : qb ? qb->rq : rb / sqrt(1 + fabs(b[2]));
    /* Transmission, between the outer ring of centres and the rim (the last half cell,
     * θo ≳ 85° at 256²): the read is clamped to the ring, so it divides by the ring's
     * |cos θo| — f held at the ring's value. Dividing the ring's f·|cos θo| by the read
     * direction's own |cos θo| would grow without bound there, and by a first-order
     * amount in the cell size that would add to T: thin-sheet's interpolant at θi 75°
     * read +0.89 % (128²: +1.85 %, 512²: −0.01 %). */
    const double h = 0.5 - 0.5 / c->res;
    if (qa && b[2] != 0) { /* the tables are projected: ÷ |cos θ| of the read direction */
        double sq[2] = {ab[0] * qrb * g + 0.5, ab[1] * qrb * g + 0.5};
        double z = !refl && qrb * g > h ? c->zrim : fabs(b[2]);
        *fab = node_pair(qa, b[2] < 0, sq) / z;
    }
    if (fba && qb && a[2] != 0) {
        double sq[2] = {ab[0] * qra * g + 0.5, 0.5 - ab[1] * qra * g};
        double z = !refl && qra * g > h ? c->zrim : fabs(a[2]);
        *fba = node_pair(qb, a[2] < 0, sq) / z;
    }
}

/* (ci·fio + co·foi) / (ci + co): the same value with the pairs swapped, bit for bit. */
static double recip(double ci, double fio, double co, double foi)
{
    return (ci * fio + co * foi) / (ci + co);
}

static double cache_eval(void *ctx, const double i[3], const double o[3])
{
    cslice qi, qo;
    int hi = prepare(ctx, i, &qi) == 0;
    double fio, foi;
    if ((i[2] > 0) != (o[2] > 0)) { /* transmission: T(i→o) alone; a grazing 0 falls in
                                        prepare or terms */
        terms(hi ? &qi : NULL, i, NULL, o, &fio, NULL);
        return fio;
    }
    int ho = prepare(ctx, o, &qo) == 0;
    terms(hi ? &qi : NULL, i, ho ? &qo : NULL, o, &fio, &foi);
    return recip(hi ? conf_at(&qi) : 1, fio, ho ? conf_at(&qo) : 1, foi);
}

/* A cache slice keeps i (the reversed term of reflection) with its prepared lookup. */
typedef struct cslice_i {
    cslice q;
    int ok; /* prepare succeeded */
    double i[3];
    double conf; /* of i */
} cslice_i;

static void *cache_slice_new(void *ctx, const double i[3])
{
    cslice_i *q = malloc(sizeof *q);
    if (!q)
        return NULL;
    memcpy(q->i, i, sizeof q->i);
    q->conf = 1;
    q->ok = prepare(ctx, i, &q->q) == 0;
    if (q->ok)
        q->conf = conf_at(&q->q);
    q->q.c = ctx;
    return q;
}

/* The same sums as cache_eval: bitwise equal to it and to the reversed order. */
static double cache_slice_eval(void *p, const double o[3])
{
    const cslice_i *q = p;
    cslice qo;
    double f, b;
    if ((q->i[2] > 0) != (o[2] > 0)) {
        terms(q->ok ? &q->q : NULL, q->i, NULL, o, &f, NULL);
        return f;
    }
    int ho = prepare(q->q.c, o, &qo) == 0;
    terms(q->ok ? &q->q : NULL, q->i, ho ? &qo : NULL, o, &f, &b);
    return recip(q->conf, f, ho ? conf_at(&qo) : 1, b);
}

static void cache_slice_free(void *p)
{
    free(p);
}

void gn_src_cache_src(gn_src_cache *c, gn_bsdf_src *out)
{
    out->ctx = c;
    out->eval = cache_eval;
    out->slice_new = cache_slice_new;
    out->slice_eval = cache_slice_eval;
    out->slice_free = cache_slice_free;
}
