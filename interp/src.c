/* src.c — the interpolant as a gn_bsdf_src (bsdf.h) for the tabulators: eval is
 * gn_interp_eval in a frame rotated about z, and the slice fast path computes the
 * displaced lobes of one incident direction once, then buckets them on a (θ, φ) grid so
 * that an evaluation sums only the lobes whose 5.5σ cap can reach o (very wide lobes are
 * kept in one list that every evaluation sums); a reflection value adds the reversed
 * term f̂(o, i) (one interpolation at o) so the slice agrees with gn_interp_eval. Also
 * gn_interp_src_table: a slice's forward values on Shirley–Chiu cell centres, each lobe
 * scattered (float, eight cells at a time with AVX2, else four; a polynomial 2^x) onto the
 * cells where it exceeds 1e-4 of its peak (8 × 8-cell blocks whose bounding box lies outside
 * its cap skipped), wide lobes onto a coarse table read bilinearly. */
#include "internal.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define WIDE (30 * IP_DEG) /* caps at least this wide: summed by every evaluation */
/* The same for an anisotropic side: its slices hold thousands of displaced lobes, and
 * binning a cap costs its bin count (~(2r/3°)·(2r/6°)), so a narrower threshold moves the
 * cost from slice_new to slice_eval, where a reflection value pays a whole displacement
 * interpolation for its reversed term anyway (bench_interp aniso, 30° → 5°: slice_new 7.6 → 0.72 ms
 * cpu, slice_eval 513 → 530 µs; a transmission value, which has no reversed term, pays more of it).
 * Isotropic sides keep WIDE: their sums stay bitwise. */
#ifndef WIDE_ANISO
#define WIDE_ANISO (5 * IP_DEG)
#endif

_Static_assert(sizeof(ip_qlobe) == 6 * sizeof(double), "ip_qlobe: six doubles (lbucket stride)");

#define NCELLS 4

struct ip_src {
    const gn_interp *ip;
    double c, s; /* rotation of the source frame: v_pab = Rz(−rot)·v_src */
    ip_src *next;
    /* gn_interp_src_table's cell centres (x, y, |z|) for cres[j] × cres[j] cells in layout
     * cmap[j] (the fine and coarse tables of two layouts), made once under ip->lock and
     * read-only after; cres[j] 0: slot free */
    double *cells[NCELLS];
    int cres[NCELLS], cmap[NCELLS];
    /* an isotropic side's reflection nodes (iso_nodes): slices at θ = k·RSTEP, made once
     * under ip->lock on first use; rstate 0 not yet, 1 made, −1 failed or not isotropic */
    struct ip_slice **rn[2];
    int rnn;
    _Atomic int rstate;
};

#define RSTEP (0.5 * IP_DEG)
/* gn_interp_src_table leaves out a lobe's cells below 1e-4 of its peak (e^−9.21) */
#define TAB_LNCUT 9.2103403719761836

/* A source context kept in the interpolant's list (under its lock), freed with it:
 * gn_bsdf_src has no release function. */
static ip_src *ip_src_alloc(const gn_interp *cip)
{
    gn_interp *ip = (gn_interp *)cip; /* the list is the only mutable part */
    ip_src *x = calloc(1, sizeof *x);
    if (!x)
        return NULL;
    pthread_mutex_lock(&ip->lock);
    x->next = ip->srcs;
    ip->srcs = x;
    pthread_mutex_unlock(&ip->lock);
    return x;
}

typedef struct bucket {
    ip_qset q;
    ip_lbuck ix; /* the lobes of q by cap */
} bucket;

typedef struct ip_slice {
    const gn_interp *ip;
    ip_src *x; /* the source it came from (its reflection nodes) */
    double c, s;
    double ipab[3]; /* the incident direction, unit, pab-opto frame (the reversed term) */
    double conf;    /* gn_ip_conf of ipab */
    int side, valid;
    double rc, rs; /* the ISO rotation applied to o */
    int iso;
    bucket b[2];
} ip_slice;

static void to_pab(const ip_src *x, const double v[3], double out[3])
{
    double a = x->c * v[0] + x->s * v[1], b = -x->s * v[0] + x->c * v[1];
    out[0] = a;
    out[1] = b;
    out[2] = v[2];
}

static double src_eval(void *ctx, const double i[3], const double o[3])
{
    ip_src *x = ctx;
    double a[3], b[3];
    to_pab(x, i, a);
    to_pab(x, o, b);
    return gn_interp_eval(x->ip, a, b);
}

static int bucket_build(bucket *b, double wide)
{
    size_t n = b->q.n;
    double *r = malloc((n ? n : 1) * sizeof *r);
    if (!r)
        return GN_ENOMEM;
    for (size_t k = 0; k < n; k++)
        r[k] = 5.5 / sqrt(b->q.l[k].k);
    int rc = gn_ip_lbuck_build(&b->ix, n ? b->q.l[0].c : NULL, sizeof *b->q.l / sizeof(double), r,
                               n, wide);
    free(r);
    return rc;
}

static void slice_free(void *p)
{
    ip_slice *sl = p;
    if (!sl)
        return;
    for (int k = 0; k < 2; k++) {
        gn_ip_qset_free(&sl->b[k].q);
        gn_ip_lbuck_free(&sl->b[k].ix);
    }
    free(sl);
}

static void *slice_new(void *ctx, const double i[3])
{
    ip_src *x = ctx;
    ip_slice *sl = calloc(1, sizeof *sl);
    if (!sl)
        return NULL;
    sl->ip = x->ip;
    sl->x = x;
    sl->c = x->c;
    sl->s = x->s;
    double a[3], ii[3];
    to_pab(x, i, a);
    gn_ip_norm(a);
    if (a[2] == 0) {
        sl->valid = 0;
        return sl;
    }
    memcpy(sl->ipab, a, sizeof a);
    sl->conf = gn_ip_conf(x->ip, a);
    sl->side = gn_ip_map(x->ip, a, NULL, ii, NULL);
    sl->iso = x->ip->side[sl->side].iso;
    double r = hypot(a[0], a[1]);
    sl->rc = r > 1e-300 ? a[0] / r : 1;
    sl->rs = r > 1e-300 ? a[1] / r : 0;
    sl->valid = 1;
    for (int part = 0; part < 2; part++) {
        if (gn_ip_query(&x->ip->side[sl->side], ii, part, NULL, &sl->b[part].q) ||
            bucket_build(&sl->b[part], sl->iso ? WIDE : WIDE_ANISO)) {
            slice_free(sl);
            return NULL;
        }
    }
    return sl;
}

/* The DSF of a slice's bucket at unit v (mesh frame): its lobes that can reach v, times
 * the support's mask. */
static double bucket_sum(const bucket *b, const double v[3])
{
    double mk = b->q.son ? gn_ip_qset_mask(&b->q, v) : 1; /* a transmission's support */
    if (mk == 0)
        return 0;
    int bin = gn_ip_lbuck_bin(v);
    double f = 0;
    for (int k = b->ix.off[bin]; k < b->ix.off[bin + 1]; k++) {
        const ip_qlobe *l = &b->q.l[b->ix.ids[k]];
        double d = gn_ip_dot(l->c, v);
        if (d >= l->cmin)
            f += l->a * exp((d - 1) * l->k);
    }
    for (size_t k = 0; k < b->ix.nwide; k++) {
        const ip_qlobe *l = &b->q.l[b->ix.wide[k]];
        double d = gn_ip_dot(l->c, v);
        if (d >= l->cmin)
            f += l->a * exp((d - 1) * l->k);
    }
    return f * mk;
}

/* The slice's forward value f̂(i, o) at v (o in the pab-opto frame, unit), capped beyond the
 * data's edge (gn_ip_qset_edge); *refl 1 when v is on i's side. */
static double slice_fwd(const ip_slice *sl, const double vp[3], int *refl)
{
    double v[3] = {vp[0], vp[1], vp[2]};
    if (sl->side)
        v[2] = -v[2];
    if (sl->iso) {
        double x = sl->rc * v[0] + sl->rs * v[1], y = -sl->rs * v[0] + sl->rc * v[1];
        v[0] = x;
        v[1] = y;
    }
    *refl = v[2] > 0;
    const bucket *b = &sl->b[v[2] > 0 ? 0 : 1];
    if (b->q.n == 0)
        return 0;
    double ve[3];
    double f = bucket_sum(b, v) / fabs(v[2]);
    if (gn_ip_qset_edge(&b->q, v, ve)) { /* beyond the data's edge: no more than at the edge */
        double fe = bucket_sum(b, ve) / b->q.ze;
        f = f < fe ? f : fe;
    }
    return f;
}

/* The reflection nodes of x (NULL where a side is not isotropic or present), made on the
 * first call. Returns 0 when there are none. */
static int iso_nodes(ip_src *x)
{
    int st = atomic_load(&x->rstate);
    if (st)
        return st == 1;
    gn_interp *ip = (gn_interp *)x->ip;
    pthread_mutex_lock(&ip->lock);
    if (atomic_load(&x->rstate) == 0) {
        int state = -1;
        x->rnn = (int)ceil((IP_PI / 2) / RSTEP) + 1;
        ip_src id; /* the pab frame */
        memset(&id, 0, sizeof id);
        id.ip = x->ip;
        id.c = 1;
        int any = 0, bad = 0;
        for (int side = 0; side < 2 && !bad; side++) {
            if (!ip->side[side].present || !ip->side[side].iso || !(ip->side[side].parts & 1))
                continue;
            x->rn[side] = calloc((size_t)x->rnn, sizeof *x->rn[side]);
            bad = !x->rn[side];
            for (int k = 0; k < x->rnn && !bad; k++) {
                double t = fmin(k * RSTEP, IP_PI / 2 - 1e-6);
                double d[3] = {sin(t), 0, side ? -cos(t) : cos(t)};
                bad = !(x->rn[side][k] = slice_new(&id, d));
                if (!bad)
                    x->rn[side][k]->x = x;
            }
            any = 1;
        }
        if (any && !bad)
            state = 1;
        atomic_store(&x->rstate, state);
    }
    int ok = atomic_load(&x->rstate) == 1;
    pthread_mutex_unlock(&ip->lock);
    return ok;
}

/* The forward reflection a → b (unit, pab frame, one side) from the nodes bracketing θa,
 * blended linearly; b is first turned by −φa. */
static double node_fwd(const ip_src *x, const double a[3], const double b[3])
{
    int side = a[2] < 0;
    ip_slice *const *rn = x->rn[side];
    if (!rn)
        return 0;
    double r = hypot(a[0], a[1]), c = r > 0 ? a[0] / r : 1, s = r > 0 ? a[1] / r : 0;
    double v[3] = {c * b[0] + s * b[1], -s * b[0] + c * b[1], b[2]};
    double u = atan2(r, fabs(a[2])) / RSTEP;
    int k = (int)floor(u);
    if (k >= x->rnn - 1)
        k = x->rnn - 2, u = k + 1;
    double w = u - k, f = 0;
    int refl;
    if (w < 1)
        f += (1 - w) * slice_fwd(rn[k], v, &refl);
    if (w > 0)
        f += w * slice_fwd(rn[k + 1], v, &refl);
    return f;
}

static double slice_eval(void *p, const double o[3])
{
    ip_slice *sl = p;
    if (!sl->valid)
        return 0;
    double v[3] = {sl->c * o[0] + sl->s * o[1], -sl->s * o[0] + sl->c * o[1], o[2]};
    gn_ip_norm(v);
    if (v[2] == 0)
        return 0;
    int refl = 0;
    double f = slice_fwd(sl, v, &refl);
    if (!refl)
        return f;
    double co = gn_ip_conf(sl->ip, v);
    if (sl->iso && iso_nodes(sl->x)) /* both orders from the nodes: bitwise reciprocal */
        return gn_ip_recip(sl->conf, node_fwd(sl->x, sl->ipab, v), co,
                           node_fwd(sl->x, v, sl->ipab));
    return gn_ip_recip(sl->conf, f, co, gn_ip_eval_fwd(sl->ip, v, sl->ipab));
}

/* The splat kernels' view of a res × res table's cells (after table_cells' doubles, in
 * one block): float planes x, y, z of rows padded to rs = a multiple of 8 (pads 0), then
 * per block of 8 rows × 8 columns (row block A, column group B at (A·rs/8 + B)·6) the
 * bounding box (x, y, z min, then max) of its real cells' floats (pads left out; an empty
 * box, min > max, where it has none). */
static size_t planes_floats(int res)
{
    size_t rs = (size_t)((res + 7) & ~7), nbr = (size_t)(res + 7) / 8;
    return 3 * (size_t)res * rs + nbr * (rs / 8) * 6;
}

static void planes_make(int res, const double *cells, float *f)
{
    int rs = (res + 7) & ~7, nbc = rs / 8;
    size_t np = (size_t)res * rs, nb = (size_t)((res + 7) / 8) * (size_t)nbc;
    float *cx = f, *cy = cx + np, *cz = cy + np, *box = cz + np;
    memset(f, 0, 3 * np * sizeof *f);
    for (size_t j = 0; j < nb; j++)
        for (int d = 0; d < 3; d++)
            box[6 * j + d] = HUGE_VALF, box[6 * j + 3 + d] = -HUGE_VALF;
    for (int a = 0; a < res; a++)
        for (int b = 0; b < res; b++) {
            const double *p = cells + 3 * ((size_t)a * res + b);
            size_t j = (size_t)a * rs + b;
            cx[j] = (float)p[0], cy[j] = (float)p[1], cz[j] = (float)p[2];
            float v[3] = {cx[j], cy[j], cz[j]};
            float *bx = box + 6 * ((size_t)(a >> 3) * nbc + (size_t)(b >> 3));
            for (int d = 0; d < 3; d++) {
                bx[d] = v[d] < bx[d] ? v[d] : bx[d];
                bx[3 + d] = v[d] > bx[3 + d] ? v[d] : bx[3 + d];
            }
        }
}

/* The cell centres of a res × res table in map's layout (gn_interp_table_cell), followed
 * by their planes (planes_make), from x's cache when it was made for res and map, else
 * made into *own (the caller frees it). NULL when out of memory. */
static const double *table_cells(ip_src *x, int res, int map, double **own)
{
    *own = NULL;
    gn_interp *ip = (gn_interp *)x->ip; /* its lock guards x->cells */
    pthread_mutex_lock(&ip->lock);
    const double *c = NULL;
    int make = 0;
    for (int j = 0; j < NCELLS && !c; j++) {
        if (x->cres[j] == res && x->cmap[j] == map)
            c = x->cells[j];
        make |= x->cres[j] == 0;
    }
    pthread_mutex_unlock(&ip->lock);
    if (c)
        return c;
    size_t n = (size_t)res * (size_t)res;
    double *t = malloc(3 * n * sizeof *t + planes_floats(res) * sizeof(float));
    if (!t)
        return NULL;
    for (int a = 0; a < res; a++)
        for (int b = 0; b < res; b++)
            gn_interp_table_cell(map, res, a, b, t + 3 * ((size_t)a * res + b));
    planes_make(res, t, (float *)(t + 3 * n));
    if (make) {
        pthread_mutex_lock(&ip->lock);
        int have = -1, fr = -1; /* another thread may have made it meanwhile */
        for (int j = 0; j < NCELLS; j++) {
            if (x->cres[j] == res && x->cmap[j] == map)
                have = j;
            if (x->cres[j] == 0 && fr < 0)
                fr = j;
        }
        if (have < 0 && fr >= 0) { /* kept for every later table of this size and map */
            x->cells[fr] = t;
            x->cres[fr] = res;
            x->cmap[fr] = map;
            have = fr;
            t = NULL;
        }
        c = have >= 0 ? x->cells[have] : NULL;
        pthread_mutex_unlock(&ip->lock);
        if (c) {
            free(t);
            return c;
        }
    }
    *own = t;
    return t;
}

/* Four floats at a time (GCC/Clang vector extensions, SSE2 on x86-64) for
 * gn_interp_src_table's splats, or eight where the CPU has AVX2 (the same operations lane
 * by lane, no FMA: bitwise the same tables either way). */
typedef float v4f __attribute__((vector_size(16)));
typedef int32_t v4i __attribute__((vector_size(16)));
typedef float v8f __attribute__((vector_size(32)));
typedef int32_t v8i __attribute__((vector_size(32)));

/* A lobe as the splat kernels take it: centre (x, y, z with its hemisphere's sign), −k/2
 * in log2 units, the squared chord of its cut-off cap, amplitude. */
typedef struct splat_lobe {
    float x, y, z, hk, qmax, amp;
} splat_lobe;

/* SPLAT_ROWS(NAME, VF, VI, ATTR) defines NAME(acc, cx, cy, cz, rs, lobe, a0, a1, bs, be):
 * for the rows a0..a1 and the whole vectors of columns [bs, be), adds the lobe's DSF to the
 * accumulators where the cell centre lies inside its cap, 0 elsewhere.
 * The lobe's value e^{k(c·o − 1)} = e^{−k|c − o|²/2} = 2^{hk·|c − o|²} (the squared
 * distance keeps the exponent accurate in float for narrow lobes), the exponent clamped at
 * −125; 2^x = 2^n·2^r with x = n + r, |r| ≤ 1/2, n rounded by the 1.5·2²³ trick (default
 * rounding mode; no fast-math), 2^r = e^{r ln 2} by its Taylor series to (r ln 2)⁶
 * (remainder below 0.347⁷/7! < 1.3e-7 relative, float rounding above it: far inside the
 * tables' 2e-4 budget) in Estrin's order, a short chain of dependent operations (the loop
 * was latency-bound on Horner's), and 2^n from its exponent bits. A vector whose cells
 * all lie outside the cap (the box's corners) is skipped. */
#define SPLAT_ROWS(NAME, VF, VI, ATTR)                                                             \
    ATTR static void NAME(float *acc, const float *cx, const float *cy, const float *cz, int rs,   \
                          const splat_lobe *l, int a0, int a1, int bs, int be)                     \
    {                                                                                              \
        const VF zero = {0};                                                                       \
        VF vx = zero + l->x, vy = zero + l->y, vz = zero + l->z, vq = zero + l->qmax;              \
        VF hk = zero + l->hk, amp = zero + l->amp, lo = zero - 125.0f;                             \
        VF big = zero + 12582912.0f;                                                               \
        for (int a = a0; a <= a1; a++) {                                                           \
            size_t rw = (size_t)a * rs;                                                            \
            for (int b = bs; b < be; b += (int)(sizeof(VF) / sizeof(float))) {                     \
                VF ox, oy, oz, ac;                                                                 \
                memcpy(&ox, cx + rw + b, sizeof ox);                                               \
                memcpy(&oy, cy + rw + b, sizeof oy);                                               \
                memcpy(&oz, cz + rw + b, sizeof oz);                                               \
                VF dx = vx - ox, dy = vy - oy, dz = vz - oz;                                       \
                VF qd = dx * dx + dy * dy + dz * dz;                                               \
                VI m = qd <= vq;                                                                   \
                VI none = {0};                                                                     \
                if (memcmp(&m, &none, sizeof m) == 0)                                              \
                    continue;                                                                      \
                VF ex = qd * hk;                                                                   \
                VI ei, li, below = ex < lo; /* ex = max(ex, lo), bitwise */                        \
                memcpy(&ei, &ex, sizeof ei);                                                       \
                memcpy(&li, &lo, sizeof li);                                                       \
                ei = (ei & ~below) | (li & below);                                                 \
                memcpy(&ex, &ei, sizeof ex);                                                       \
                VF n = (ex + big) - big;                                                           \
                VF r = (ex - n) * 0.693147181f; /* r ln 2 ∈ [−0.347, 0.347] */                 \
                VF r2 = r * r;                                                                     \
                VF p01 = r + 1.0f, p23 = r * (1.0f / 6) + 0.5f;                                    \
                VF p45 = r * (1.0f / 120) + 1.0f / 24, p6 = r2 * (1.0f / 720);                     \
                VF pe = p01 + r2 * p23 + (r2 * r2) * (p45 + p6);                                   \
                VI e = (__builtin_convertvector(n, VI) + 127) << 23;                               \
                VF two_n;                                                                          \
                memcpy(&two_n, &e, sizeof two_n);                                                  \
                VF f = pe * two_n * amp;                                                           \
                VI fb;                                                                             \
                memcpy(&fb, &f, sizeof fb);                                                        \
                fb &= m;                                                                           \
                memcpy(&f, &fb, sizeof f);                                                         \
                memcpy(&ac, acc + rw + b, sizeof ac);                                              \
                ac += f;                                                                           \
                memcpy(acc + rw + b, &ac, sizeof ac);                                              \
            }                                                                                      \
        }                                                                                          \
    }

SPLAT_ROWS(splat_rows4, v4f, v4i, )
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SPLAT_AVX2 1
SPLAT_ROWS(splat_rows8, v8f, v8i, __attribute__((target("avx2"))))
#endif

/* Mesh frame of the slice → src's frame (the inverse of slice_eval's maps). */
static void mesh_to_src(const ip_slice *sl, const double v[3], double o[3])
{
    double x = v[0], y = v[1], z = v[2];
    if (sl->iso) {
        double a = sl->rc * x - sl->rs * y, b = sl->rs * x + sl->rc * y;
        x = a, y = b;
    }
    if (sl->side)
        z = -z;
    o[0] = sl->c * x - sl->s * y;
    o[1] = sl->s * x + sl->c * y;
    o[2] = z;
}

/* src's frame → the slice's mesh frame (slice_eval's maps: the frame rotation, then the
 * back side's z-mirror and the ISO rotation), unit o. */
static void src_to_mesh(const ip_slice *sl, const double o[3], double v[3])
{
    double x = sl->c * o[0] + sl->s * o[1], y = -sl->s * o[0] + sl->c * o[1], z = o[2];
    if (sl->side)
        z = -z;
    if (sl->iso) {
        double a = sl->rc * x + sl->rs * y, b = -sl->rs * x + sl->rc * y;
        x = a, y = b;
    }
    v[0] = x;
    v[1] = y;
    v[2] = z;
    gn_ip_norm(v);
}

int gn_interp_src_conf(const gn_bsdf_src *src, const double i[3], double *conf)
{
    if (!src || src->slice_eval != slice_eval)
        return GN_EINVAL;
    const ip_src *x = src->ctx;
    double a[3];
    to_pab(x, i, a);
    gn_ip_norm(a);
    *conf = gn_ip_conf(x->ip, a);
    return 0;
}

/* One table's float planes for the splats: cell centres as x, y, z planes in rows padded to
 * a multiple of 8 floats (pads 0, never read back; made once per size and layout with the
 * cells), and the accumulators of both out hemispheres (acc + h·np). */
typedef struct splat_grid {
    int res, rs; /* rs: a multiple of 8 */
    int map;     /* GN_TAB_* */
    int avx2;    /* the CPU has AVX2: eight cells at a time */
    size_t np;
    float *acc;
    const float *cx, *cy, *cz;
    const double *cells; /* table_cells' (x, y, z) per cell */
    const float *box;    /* planes_make's 8 × 8-cell bounding boxes */
} splat_grid;

/* Allocates g for res (cells from x's cache or own, *own to free); GN_ENOMEM. */
static int grid_new(ip_src *x, int res, int map, splat_grid *g, double **own)
{
    g->res = res;
    g->map = map;
    g->rs = (res + 7) & ~7;
    g->np = (size_t)res * (size_t)g->rs;
    g->acc = calloc(2 * g->np + 8, sizeof *g->acc);
#ifdef SPLAT_AVX2
    g->avx2 = __builtin_cpu_supports("avx2");
#else
    g->avx2 = 0;
#endif
    const double *cells = g->acc ? table_cells(x, res, map, own) : NULL;
    g->cells = cells;
    if (!cells) {
        free(g->acc);
        g->acc = NULL;
        return GN_ENOMEM;
    }
    const float *f = (const float *)(cells + 3 * (size_t)res * (size_t)res);
    g->cx = f, g->cy = f + g->np, g->cz = f + 2 * g->np, g->box = f + 3 * g->np;
    return 0;
}

/* Whether block box bx (splat_grid.box) lies surely outside the cap of a lobe centred at
 * c (its float centre, z signed for the hemisphere, in double) whose squared chord is
 * qmax: its least squared distance to c exceeds lim = qmax·(1 + 1e-5) + 1e-9, a margin far
 * above the kernels' float rounding of |c − o|² (a few 1e-7 relative), so every cell of it
 * would get 0 there: skipping it leaves the table as it is, bit for bit. An empty box
 * (min +∞, max −∞) is at distance +∞. */
static inline int box_out(const float *bx, const double c[3], double lim)
{
    double q = 0;
    for (int d = 0; d < 3; d++) {
        double lo = bx[d], hi = bx[3 + d];
        double e = c[d] < lo ? lo - c[d] : c[d] > hi ? c[d] - hi : 0;
        q += e * e;
    }
    return q > lim;
}

/* Adds lobe l (centre c in src's frame, zs the sign of its hemisphere's z) to the cells of
 * hemisphere h of g where it is above 1e-4 of its peak and inside its cut-off cap, within
 * the rows [r0, r1] and columns [c0, c1]. */
static void splat(const splat_grid *g, const ip_qlobe *l, const double c[3], int zs, int h, int r0,
                  int r1, int c0, int c1)
{
    int res = g->res, rs = g->rs;
    float *ah = g->acc + (size_t)h * g->np;
    /* the splat stops where the lobe falls below 1e-4 of its peak (or at its cut-off cap,
     * when that is nearer) */
    double cmin = fmax(l->cmin, 1 - TAB_LNCUT / l->k);
    int a0 = 0, a1 = res - 1, b0 = 0, b1 = res - 1;
    if (cmin > -1) {
        /* cells within the cap: their disk points lie within the chord of the cap radius
         * of c's (projection to the disk is 1-Lipschitz); the concentric map's square
         * coordinates (a = r, b = (4/π)·r·φ in its octant, [−1,1]²) have |∇a| = 1 and
         * |∇b| = (4/π)√(1 + φ²) ≤ √(16/π² + 1) < 1.62, halved for [0,1]²: each moves at
         * most 0.81× the chord (√(16/π² + 1)/2 = 0.80950); + 1.5 cells */
        double chord = sqrt(2 * (1 - cmin)), sq[2];
        double pr = hypot(c[0], c[1]), px = c[0], py = c[1];
        if (g->map == GN_TAB_EQUAL_AREA) {
            /* the equal-area disk point xy/√(1 + |z|) moves at most the arc (radially
             * cos(θ/2)/√2, across 1/(√2·cos(θ/2)) ≤ 1 on the hemisphere), not the chord */
            chord = acos(cmin < -1 ? -1 : cmin);
            double zz = fabs(c[2]), ea = 1 / sqrt(1 + (zz < 1 ? zz : 1));
            px *= ea, py *= ea, pr *= ea;
        }
        if (pr > 1)
            px /= pr, py /= pr;
        gn_sc_disk_to_square(px, py, sq);
        double hw = 0.81 * chord * res + 1.5;
        a0 = (int)floor(sq[0] * res - 0.5 - hw), a1 = (int)ceil(sq[0] * res - 0.5 + hw);
        b0 = (int)floor(sq[1] * res - 0.5 - hw), b1 = (int)ceil(sq[1] * res - 0.5 + hw);
        a0 = a0 < 0 ? 0 : a0, b0 = b0 < 0 ? 0 : b0;
        a1 = a1 > res - 1 ? res - 1 : a1, b1 = b1 > res - 1 ? res - 1 : b1;
    }
    a0 = a0 < r0 ? r0 : a0, a1 = a1 > r1 ? r1 : a1;
    b0 = b0 < c0 ? c0 : b0, b1 = b1 > c1 ? c1 : b1;
    if (a0 > a1 || b0 > b1)
        return;
    splat_lobe sl = {(float)c[0],
                     (float)c[1],
                     (float)(zs * c[2]),
                     (float)(-0.5 * l->k * 1.4426950408889634), /* log2 e */
                     (float)(2 * (1 - cmin)),
                     (float)l->a};
    /* whole 8-cell groups, ≤ rs, for both kernels: the same cells (in-cap cells just
     * outside the box are reached by a group) make the same table */
    int bs = b0 & ~7, be = (b1 + 8) & ~7;
    /* by blocks of 8 rows: each run of column groups whose boxes may meet the cap (the
     * box's corners of a cap's bounding box mostly do not: 62 % of the groups it spans
     * for walter-iso's tables) */
    int nbc = rs / 8;
    double lc[3] = {sl.x, sl.y, sl.z}, lim = (double)sl.qmax * (1 + 1e-5) + 1e-9;
    for (int A = a0 >> 3; A <= a1 >> 3; A++) {
        int ra = A * 8 > a0 ? A * 8 : a0, rb = A * 8 + 7 < a1 ? A * 8 + 7 : a1;
        const float *brow = g->box + 6 * (size_t)A * nbc;
        for (int B = bs >> 3; B < be >> 3; B++) {
            if (box_out(brow + 6 * B, lc, lim))
                continue;
            int E = B + 1;
            while (E < be >> 3 && !box_out(brow + 6 * E, lc, lim))
                E++;
#ifdef SPLAT_AVX2
            if (g->avx2)
                splat_rows8(ah, g->cx, g->cy, g->cz, rs, &sl, ra, rb, 8 * B, 8 * E);
            else
#endif
                splat_rows4(ah, g->cx, g->cy, g->cz, rs, &sl, ra, rb, 8 * B, 8 * E);
            B = E;
        }
    }
}

/* Two resolutions: a lobe whose σ spans at least TAB_WIDE cells of the coarse table
 * (res / TAB_COARSE per side, when that is ≥ 16) is splatted there and read bilinearly at
 * the fine cell centres inside the square's border band; the others, and the wide ones in
 * the band, go onto the fine table. A lobe's angular σ = 1/√k maps to at most σ in disk
 * units (the projection is 1-Lipschitz); the band (TAB_BAND coarse cells from the square's
 * edge: the disk's rim, where o_z = √(1 − r²) makes any lobe steep in disk coordinates) is
 * where bilinear coarse values would be wrong. tests/post/test_srccache.c bounds the
 * error against the forward interpolation. */
#define TAB_COARSE 4
#define TAB_WIDE 4.0
#define TAB_BAND 4

/* slice_new without the buckets (the tables sum every lobe; binning them costs ~2 % of a
 * tree build): the displaced lobes of i and the frame maps, into *sl (zeroed first; freed
 * by slice_free). GN_ENOMEM. */
static int table_slice(ip_src *x, const double i[3], ip_slice *sl)
{
    memset(sl, 0, sizeof *sl);
    sl->ip = x->ip;
    sl->x = x;
    sl->c = x->c;
    sl->s = x->s;
    double a[3], ii[3];
    to_pab(x, i, a);
    gn_ip_norm(a);
    if (a[2] == 0)
        return 0; /* valid 0: an empty table */
    sl->side = gn_ip_map(x->ip, a, NULL, ii, NULL);
    sl->iso = x->ip->side[sl->side].iso;
    double r = hypot(a[0], a[1]);
    sl->rc = r > 1e-300 ? a[0] / r : 1;
    sl->rs = r > 1e-300 ? a[1] / r : 0;
    sl->valid = 1;
    for (int part = 0; part < 2; part++)
        if (gn_ip_query(&x->ip->side[sl->side], ii, part, NULL, &sl->b[part].q))
            return GN_ENOMEM;
    return 0;
}

/* The zones where q's mask is certain from o·sc (internal.h): the least and largest of
 * the radii bound r(ψ), so the mask is 1 below the angle rmin and 0 beyond
 * rmax + IP_SUP_RAMP, each tightened by 1e-7 rad and 1e-12 in z. */
void gn_ip_sup_zbounds(const ip_qset *q, double *zin, double *zout)
{
    double rmin = HUGE_VAL, rmax = -HUGE_VAL;
    int ok = q->son != 0;
    for (int k = 0; k < IP_NSUP; k++) {
        double r = q->sr[k];
        ok &= isfinite(r);
        rmin = r < rmin ? r : rmin;
        rmax = r > rmax ? r : rmax;
    }
    double lim = rmax + IP_SUP_RAMP + 1e-7;
    /* each test only where the angle is well inside (0, π), where cos is steep enough for
     * the margins: the angle's cosine is z/|w'| with |w'| (w in the frame) 1 to ~1e-15 */
    *zin = ok && rmin > 1e-4 && rmin < IP_PI - 1e-4 ? cos(rmin - 1e-7) + 1e-12 : HUGE_VAL;
    *zout = ok && lim > 1e-4 && lim < IP_PI - 1e-4 ? cos(lim) - 1e-12 : -HUGE_VAL;
}

/* Which cells of a table's hemisphere the support of q can reach (gn_ip_sup_zbounds'
 * certain zones, else gn_ip_qset_mask decides): cls[k] is 0 (mask 0), 1 (mask 1) or 2
 * (the ring between) for each cell k of the res × res hemisphere h, whose mesh-frame
 * directions w the cells give (src_to_mesh of (x, y, ±z)), classified by w·c; the
 * bounding rows [*a0, *a1] and columns [*b0, *b1] of the cells not 0 (a0 > a1: none).
 * Cells with z ≤ 0 are 0 (the table holds 0 there). */
static void support_cells(const ip_slice *sl, const ip_qset *q, int h, const double *cells, int res,
                          uint8_t *cls, int *a0, int *a1, int *b0, int *b1)
{
    double zin, zout;
    gn_ip_sup_zbounds(q, &zin, &zout);
    /* w·sc = (M·o)·sc = o·(Mᵀ·sc) for src_to_mesh's orthogonal map M (mesh_to_src is
     * Mᵀ): one dot product a cell, o unit to a few 1e-16, far inside the zones' 1e-12 */
    double sc[3];
    mesh_to_src(sl, q->sc, sc);
    *a0 = res, *a1 = -1, *b0 = res, *b1 = -1;
    for (int a = 0; a < res; a++)
        for (int b = 0; b < res; b++) {
            size_t k = (size_t)a * res + b;
            double z = cells[3 * k + 2];
            uint8_t c = 0;
            if (z > 0) {
                double zc = cells[3 * k] * sc[0] + cells[3 * k + 1] * sc[1] + (h ? -z : z) * sc[2];
                c = zc > zin ? 1 : zc < zout ? 0 : 2;
            }
            cls[k] = c;
            if (c) {
                *a0 = a < *a0 ? a : *a0, *a1 = a > *a1 ? a : *a1;
                *b0 = b < *b0 ? b : *b0, *b1 = b > *b1 ? b : *b1;
            }
        }
}

void gn_interp_table_cell(int map, int res, int a, int b, double d[3])
{
    double q[2];
    gn_sc_square_to_disk((a + 0.5) / res, (b + 0.5) / res, q);
    double r2 = q[0] * q[0] + q[1] * q[1];
    if (map == GN_TAB_EQUAL_AREA) { /* ρ² = 1 − z, so the (x, y) scale is √(2 − ρ²) */
        r2 = r2 > 1 ? 1 : r2;
        double sc = sqrt(2 - r2);
        d[0] = q[0] * sc;
        d[1] = q[1] * sc;
        d[2] = 1 - r2;
        return;
    }
    d[0] = q[0];
    d[1] = q[1];
    d[2] = sqrt(fmax(0, 1 - r2));
}

int gn_interp_src_table(const gn_bsdf_src *src, const double i[3], int res, float *out)
{
    return gn_interp_src_table_map(src, i, res, GN_TAB_PROJECTED, out);
}

/* The caps beyond a query's data edge (gn_ip_qset_edge) for a table: f̂ at RING_N
 * points of the edge's circle |z| = q->ze on the side sgn of the mesh frame, at azimuths
 * 2πj/RING_N, into ring; a cell beyond the edge reads them linearly in its azimuth (0.35°
 * apart). Each lobe is summed only over the points its cap reaches. */
#define RING_N 1024
static void edge_ring(const ip_qset *q, int sgn, double *ring)
{
    double sr = sqrt(1 - q->ze * q->ze), step = 2 * IP_PI / RING_N, zr = sgn * q->ze;
    double px[RING_N], py[RING_N];
    for (int j = 0; j < RING_N; j++)
        px[j] = sr * cos(step * j), py[j] = sr * sin(step * j);
    memset(ring, 0, RING_N * sizeof *ring);
    /* each lobe onto the ring points its cap reaches: c·p = sr·ρ·cos(φ − φc) + z·ze with
     * z = sgn·c_z, ≥ cmin where cos(φ − φc) ≥ X (one point of margin either way, the exact
     * test then decides); the sums per point in lobe order, as a loop over points would */
    for (size_t k = 0; k < q->n; k++) {
        const ip_qlobe *l = &q->l[k];
        double rho = hypot(l->c[0], l->c[1]), z = sgn * l->c[2];
        int j0 = 0, j1 = RING_N - 1;
        if (rho > 1e-12) {
            double X = (l->cmin - z * q->ze) / (sr * rho);
            if (X > 1 + 1e-9)
                continue;
            if (X > -1) {
                double pc = atan2(l->c[1], l->c[0]), dp = acos(X < 1 ? X : 1);
                j0 = (int)floor((pc - dp) / step) - 1;
                j1 = (int)ceil((pc + dp) / step) + 1;
                if (j1 - j0 >= RING_N)
                    j0 = 0, j1 = RING_N - 1;
            }
        }
        for (int jj = j0; jj <= j1; jj++) {
            int j = ((jj % RING_N) + RING_N) % RING_N;
            double d = l->c[0] * px[j] + l->c[1] * py[j] + l->c[2] * zr;
            if (d >= l->cmin)
                ring[j] += l->a * exp((d - 1) * l->k);
        }
    }
    for (int j = 0; j < RING_N; j++) {
        if (ring[j] == 0)
            continue;
        double p[3] = {px[j], py[j], zr};
        ring[j] = ring[j] * gn_ip_qset_mask(q, p) / q->ze;
    }
}

/* Hemisphere h's cells beyond q's edge in a res × res table (out: that hemisphere's
 * values) capped by the ring, read at each cell's mesh-frame azimuth. */
static void edge_cap(const ip_slice *sl, const ip_qset *q, int h, const double *cells, int res,
                     const double *ring, float *out)
{
    size_t n = (size_t)res * (size_t)res;
    for (size_t k = 0; k < n; k++) {
        double z = cells[3 * k + 2];
        if (!(z > 0) || !(z < q->ze))
            continue;
        double o[3] = {cells[3 * k], cells[3 * k + 1], h ? -z : z}, w[3];
        src_to_mesh(sl, o, w);
        double u = atan2(w[1], w[0]) / (2 * IP_PI) * RING_N;
        if (u < 0)
            u += RING_N;
        int j = (int)u;
        double t = u - j;
        j = j >= RING_N ? 0 : j;
        float fe = (float)((1 - t) * ring[j] + t * ring[(j + 1) % RING_N]);
        out[k] = out[k] < fe ? out[k] : fe;
    }
}

/* The hemispheres in hmask (bit h) of sl's table in layout map, into out (the others'
 * values left as they are), with f̂ capped beyond each part's data edge (edge_cap). 0 or
 * GN_ENOMEM. */
static int table_fill(ip_src *x, const ip_slice *sl, int res, int map, unsigned hmask, float *out)
{
    size_t n = (size_t)res * (size_t)res;
    int cr = res / TAB_COARSE >= 16 ? res / TAB_COARSE : 0;
    double *own = NULL, *own2 = NULL;
    splat_grid g = {0}, gc = {0};
    int rc = grid_new(x, res, map, &g, &own);
    if (!rc && cr)
        rc = grid_new(x, cr, map, &gc, &own2);
    const double *cells = g.cells;
    if (rc) {
        free(g.acc);
        free(gc.acc);
        free(own);
        free(own2);
        return GN_ENOMEM;
    }
    /* σ (radians ≈ disk units) at or above which a lobe goes to the coarse table: TAB_WIDE
     * coarse cells of the disk's diameter 2 */
    double wide = cr ? TAB_WIDE * 2.0 / cr : HUGE_VAL;
    if (map == GN_TAB_EQUAL_AREA) /* its disk moves ≥ 1/√2 of a radian near the pole */
        wide *= sqrt(2.0);
    double kwide = 1 / (wide * wide);
    int nc = 0, band = TAB_BAND * TAB_COARSE;
    /* a part with a support (transmission) is splatted only within the bounding rows and
     * columns of the cells its mask does not zero (support_cells; the others' values are
     * multiplied by 0 below, so the table is the same), and the coarse table only where
     * the bilinear reads of those rows and columns fall */
    uint8_t *cls[2] = {NULL, NULL};
    for (int part = 0; part < 2 && sl->valid; part++) {
        const ip_qset *q = &sl->b[part].q;
        /* the hemisphere of src's frame this part's lobes light: mesh z > 0 is part 0 */
        int zs = (part ? -1 : 1) * (sl->side ? -1 : 1), h = zs < 0;
        if (!(hmask >> h & 1u))
            continue; /* another layout's hemisphere */
        int A0 = 0, A1 = res - 1, B0 = 0, B1 = res - 1, CA0 = 0, CA1 = cr - 1, CB0 = 0,
            CB1 = cr - 1;
        if (q->son && !cls[h] && (cls[h] = malloc(n))) {
            support_cells(sl, q, h, cells, res, cls[h], &A0, &A1, &B0, &B1);
            if (cr && A0 <= A1) { /* coarse rows ⌊(a + 0.5)·cr/res − 0.5⌋ and the next */
                CA0 = (int)floor((A0 + 0.5) * cr / res - 0.5) - 1;
                CA1 = (int)floor((A1 + 0.5) * cr / res - 0.5) + 2;
                CB0 = (int)floor((B0 + 0.5) * cr / res - 0.5) - 1;
                CB1 = (int)floor((B1 + 0.5) * cr / res - 0.5) + 2;
                CA0 = CA0 < 0 ? 0 : CA0, CB0 = CB0 < 0 ? 0 : CB0;
                CA1 = CA1 > cr - 1 ? cr - 1 : CA1, CB1 = CB1 > cr - 1 ? cr - 1 : CB1;
            }
            if (A0 > A1)
                continue; /* the mask zeroes every cell */
        }
#define CLIP_SPLAT(G, R0, R1, C0, C1, BA0, BA1, BB0, BB1)                                          \
    splat(G, l, c, zs, h, (R0) > (BA0) ? (R0) : (BA0), (R1) < (BA1) ? (R1) : (BA1),                \
          (C0) > (BB0) ? (C0) : (BB0), (C1) < (BB1) ? (C1) : (BB1))
        for (size_t k = 0; k < q->n; k++) {
            const ip_qlobe *l = &q->l[k];
            double c[3];
            mesh_to_src(sl, l->c, c);
            if (l->k > kwide) {
                CLIP_SPLAT(&g, 0, res - 1, 0, res - 1, A0, A1, B0, B1);
                continue;
            }
            nc++;
            CLIP_SPLAT(&gc, 0, cr - 1, 0, cr - 1, CA0, CA1, CB0, CB1);
            /* the band on the fine table: two row strips, two column strips */
            CLIP_SPLAT(&g, 0, band - 1, 0, res - 1, A0, A1, B0, B1);
            CLIP_SPLAT(&g, res - band, res - 1, 0, res - 1, A0, A1, B0, B1);
            CLIP_SPLAT(&g, band, res - band - 1, 0, band - 1, A0, A1, B0, B1);
            CLIP_SPLAT(&g, band, res - band - 1, res - band, res - 1, A0, A1, B0, B1);
        }
#undef CLIP_SPLAT
    }
    int *cib = nc ? malloc((size_t)res * sizeof *cib) : NULL;
    double *cfb = nc ? malloc((size_t)res * sizeof *cfb) : NULL;
    if (nc && (!cib || !cfb)) {
        free(cib);
        free(cfb);
        free(cls[0]);
        free(cls[1]);
        free(g.acc);
        free(gc.acc);
        free(own);
        free(own2);
        return GN_ENOMEM;
    }
    for (int b = band; nc && b < res - band; b++) { /* the columns' coarse cells, weights */
        double v = (b + 0.5) * cr / res - 0.5;
        v = v < 0 ? 0 : v > cr - 1 ? cr - 1 : v;
        cib[b] = (int)v < cr - 1 ? (int)v : cr - 2;
        cfb[b] = v - cib[b];
    }
    if (nc) /* the coarse table read bilinearly at the fine cell centres, added in */
        for (int h = 0; h < 2; h++) {
            if (!(hmask >> h & 1u))
                continue;
            const float *ch = gc.acc + (size_t)h * gc.np;
            float *fh = g.acc + (size_t)h * g.np;
            for (int a = band; a < res - band; a++) {
                double u = (a + 0.5) * cr / res - 0.5;
                u = u < 0 ? 0 : u > cr - 1 ? cr - 1 : u;
                int ia = (int)u < cr - 1 ? (int)u : cr - 2;
                double fa = u - ia;
                const float *r0 = ch + (size_t)ia * gc.rs, *r1 = r0 + gc.rs;
                for (int b = band; b < res - band; b++) {
                    int ib = cib[b];
                    double fb = cfb[b];
                    fh[(size_t)a * g.rs + b] +=
                        (float)((1 - fa) * ((1 - fb) * r0[ib] + fb * r0[ib + 1]) +
                                fa * ((1 - fb) * r1[ib] + fb * r1[ib + 1]));
                }
            }
        }
    for (int h = 0; h < 2; h++) {
        if (!(hmask >> h & 1u))
            continue;
        /* the part this hemisphere holds (as in the splats above) and its support */
        int part = (h == 1) != (sl->side != 0);
        const ip_qset *q = sl->valid ? &sl->b[part].q : NULL;
        for (int a = 0; a < res; a++)
            for (int b = 0; b < res; b++) {
                size_t k = (size_t)a * res + b;
                double z = cells[3 * k + 2];
                double v = g.acc[(size_t)h * g.np + (size_t)a * g.rs + b];
                if (q && q->son && z > 0 && v != 0 && (!cls[h] || cls[h][k] != 1)) {
                    if (cls[h] && cls[h][k] == 0) {
                        v = 0;
                    } else {
                        double o[3] = {cells[3 * k], cells[3 * k + 1], h ? -z : z}, w[3];
                        src_to_mesh(sl, o, w);
                        v *= gn_ip_qset_mask(q, w);
                    }
                }
                out[(size_t)h * n + k] = z > 0 ? (float)(v / z) : 0.0f;
            }
        if (q && q->ze > 0) {
            double ring[RING_N];
            edge_ring(q, part ? -1 : 1, ring);
            edge_cap(sl, q, h, cells, res, ring, out + (size_t)h * n);
        }
    }
    free(cib);
    free(cfb);
    free(cls[0]);
    free(cls[1]);
    free(g.acc);
    free(gc.acc);
    free(own);
    free(own2);
    return 0;
}

int gn_interp_src_table_map(const gn_bsdf_src *src, const double i[3], int res, int map, float *out)
{
    if (!src || src->slice_eval != slice_eval || res < 2 ||
        (map != GN_TAB_PROJECTED && map != GN_TAB_EQUAL_AREA && map != GN_TAB_EA_REFL))
        return GN_EINVAL;
    ip_src *x = src->ctx;
    ip_slice *sl = malloc(sizeof *sl);
    if (!sl || table_slice(x, i, sl)) {
        if (sl)
            slice_free(sl);
        return GN_ENOMEM;
    }
    int rc;
    if (map == GN_TAB_EA_REFL) { /* i's own side (reflection) equal-area, the other projected */
        rc = table_fill(x, sl, res, GN_TAB_EQUAL_AREA, 1u << (sl->side ? 1 : 0), out);
        if (!rc)
            rc = table_fill(x, sl, res, GN_TAB_PROJECTED, 1u << (sl->side ? 0 : 1), out);
    } else {
        rc = table_fill(x, sl, res, map, 3u, out);
    }
    slice_free(sl);
    return rc;
}

/* src->ctx is owned by ip (released by gn_interp_free); on allocation failure src is
 * all NULL. */
void gn_interp_src(const gn_interp *ip, double rot_deg, gn_bsdf_src *src)
{
    ip_src *x = ip_src_alloc(ip);
    memset(src, 0, sizeof *src);
    if (!x)
        return;
    x->ip = ip;
    x->c = cos(rot_deg * IP_DEG);
    x->s = sin(rot_deg * IP_DEG);
    src->ctx = x;
    src->eval = src_eval;
    src->recip_refl = 1; /* gn_interp_eval's reflection: bitwise equal in both orders */
    src->slice_new = slice_new;
    src->slice_eval = slice_eval;
    src->slice_free = slice_free;
}

void gn_ip_srcs_free(gn_interp *ip)
{
    for (ip_src *x = ip->srcs; x;) {
        ip_src *n = x->next;
        for (int j = 0; j < NCELLS; j++)
            free(x->cells[j]);
        for (int side = 0; side < 2; side++) {
            for (int k = 0; x->rn[side] && k < x->rnn; k++)
                slice_free(x->rn[side][k]);
            free(x->rn[side]);
        }
        free(x);
        x = n;
    }
    ip->srcs = NULL;
}
