/* src.c — the interpolant as a gn_bsdf_src (bsdf.h) for the tabulators: eval is
 * gn_interp_eval in a frame rotated about z, and the slice fast path computes the
 * displaced lobes of one incident direction once, then buckets them on a (θ, φ) grid so
 * that an evaluation sums only the lobes whose 5.5σ cap can reach o (very wide lobes are
 * kept in one list that every evaluation sums). */
#include "internal.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#define WIDE (30 * IP_DEG) /* caps at least this wide: summed by every evaluation */

_Static_assert(sizeof(ip_qlobe) == 6 * sizeof(double), "ip_qlobe: six doubles (lbucket stride)");

struct ip_src {
    const gn_interp *ip;
    double c, s; /* rotation of the source frame: v_pab = Rz(−rot)·v_src */
    ip_src *next;
};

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
    double c, s;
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

static int bucket_build(bucket *b)
{
    size_t n = b->q.n;
    double *r = malloc((n ? n : 1) * sizeof *r);
    if (!r)
        return GN_ENOMEM;
    for (size_t k = 0; k < n; k++)
        r[k] = 5.5 / sqrt(b->q.l[k].k);
    int rc = gn_ip_lbuck_build(&b->ix, n ? b->q.l[0].c : NULL, sizeof *b->q.l / sizeof(double), r,
                               n, WIDE);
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
    sl->c = x->c;
    sl->s = x->s;
    double a[3], ii[3];
    to_pab(x, i, a);
    gn_ip_norm(a);
    if (a[2] == 0) {
        sl->valid = 0;
        return sl;
    }
    sl->side = gn_ip_map(x->ip, a, NULL, ii, NULL);
    sl->iso = x->ip->side[sl->side].iso;
    double r = hypot(a[0], a[1]);
    sl->rc = r > 1e-300 ? a[0] / r : 1;
    sl->rs = r > 1e-300 ? a[1] / r : 0;
    sl->valid = 1;
    for (int part = 0; part < 2; part++) {
        if (gn_ip_query(&x->ip->side[sl->side], ii, part, NULL, &sl->b[part].q) ||
            bucket_build(&sl->b[part])) {
            slice_free(sl);
            return NULL;
        }
    }
    return sl;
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
    if (sl->side)
        v[2] = -v[2];
    if (sl->iso) {
        double x = sl->rc * v[0] + sl->rs * v[1], y = -sl->rs * v[0] + sl->rc * v[1];
        v[0] = x;
        v[1] = y;
    }
    const bucket *b = &sl->b[v[2] > 0 ? 0 : 1];
    if (b->q.n == 0)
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
    return f / fabs(v[2]);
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
    src->slice_new = slice_new;
    src->slice_eval = slice_eval;
    src->slice_free = slice_free;
}

void gn_ip_srcs_free(gn_interp *ip)
{
    for (ip_src *x = ip->srcs; x;) {
        ip_src *n = x->next;
        free(x);
        x = n;
    }
    ip->srcs = NULL;
}
