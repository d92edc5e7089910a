/* srccache2.c — an anisotropic source (f depends on i and o, no symmetry) tabulated once
 * as forward slices at a 2-D lattice of incident nodes, for the TT4 builder on an
 * anisotropic interpolant (whose own evaluation is a displacement interpolation per pair,
 * ~1 ms). The nodes are the (n + 1)² corners of an n × n grid on the Shirley–Chiu square of
 * each incident side (equal projected solid angle per cell, the same map the tensor tree
 * bins incidence with; the rim pulled in to θ = 90° − 1e-6 rad). Each node's slice is
 * tabulated on res × res Shirley–Chiu cell centres per out hemisphere by
 * gn_interp_src_table (any other source by slice_eval at every cell), the slice released;
 * the tables are built on nthreads threads.
 *
 * A forward value T(i→o) blends the four nodes of i's square cell bilinearly (weights in
 * the square's coordinates; exact at a node). Each node's table is read bilinearly at o
 * advected: o rotated by the smallest rotation that takes i's specular direction to the
 * node's (mirror (−x, −y, z) for o on i's side, the straight-through −i for o on the other
 * side: the refraction index is the interpolant's own, not known here), so a narrow peak
 * moves with i between nodes instead of being a blend of four offset copies (flag
 * GN_SC2_PLAIN reads the tables at o itself, for comparison). A rotated o that crosses the
 * horizon is read mirrored back into o's hemisphere.
 *
 * Reciprocity as post/srccache.c: reflection is (c(i)·T(i→o) + c(o)·T(o→i)) / (c(i) + c(o)),
 * c the source's confidence (gn_interp_src_conf; 1 for other sources) at the nodes,
 * blended with the tables' weights; both orders compute the same two terms with the same
 * operations, so the value is bitwise reciprocal. Transmission is T(i→o) only. */
#include "internal.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>


struct gn_src_cache2 {
    gn_bsdf_src src;
    int n;               /* grid cells per square side: (n + 1)² nodes per incident side */
    int res;             /* table cells per square side per out hemisphere */
    int plain;           /* 1: no advection */
    float **tab[2];      /* tab[side][a·(n+1) + b]: 2·res² values (o front, then o back) */
    double *conf[2];     /* the source's confidence at each node (1: none given) */
    double (*dir[2])[3]; /* each node's incident direction (unit, src's frame) */
};

/* The node at square corner (a/n, b/n) of a side: its unit direction. */
static void node_dir(int n, int side, int a, int b, double d[3])
{
    double p[2];
    gn_sc_square_to_disk((double)a / n, (double)b / n, p);
    double r = hypot(p[0], p[1]), rmax = cos(1e-6);
    if (r > rmax) {
        p[0] *= rmax / r;
        p[1] *= rmax / r;
    }
    double z = sqrt(fmax(0, 1 - p[0] * p[0] - p[1] * p[1]));
    d[0] = p[0];
    d[1] = p[1];
    d[2] = side ? -z : z;
}

typedef struct job {
    gn_src_cache2 *c;
    int next, total, fail;
    pthread_mutex_t lock;
} job;

static void job_fail(job *j)
{
    pthread_mutex_lock(&j->lock);
    j->fail = 1;
    pthread_mutex_unlock(&j->lock);
}

/* Tabulate one node: the interpolant's own tabulation, else slice_eval at every cell. */
static int tabulate(const gn_src_cache2 *c, const double i[3], float *t)
{
    int rc = gn_interp_src_table(&c->src, i, c->res, t);
    if (rc != GN_EINVAL)
        return rc;
    if (!c->src.slice_new)
        return GN_EINVAL;
    void *s = c->src.slice_new(c->src.ctx, i);
    if (!s)
        return GN_ENOMEM;
    int r = c->res;
    for (int h = 0; h < 2; h++)
        for (int a = 0; a < r; a++)
            for (int b = 0; b < r; b++) {
                double d[2];
                gn_sc_square_to_disk((a + 0.5) / r, (b + 0.5) / r, d);
                double z = sqrt(fmax(0, 1 - d[0] * d[0] - d[1] * d[1]));
                double o[3] = {d[0], d[1], h ? -z : z};
                t[((size_t)h * r + a) * r + b] = (float)c->src.slice_eval(s, o);
            }
    c->src.slice_free(s);
    return 0;
}

static void *worker(void *p)
{
    job *j = p;
    gn_src_cache2 *c = j->c;
    int nn = (c->n + 1) * (c->n + 1);
    for (;;) {
        pthread_mutex_lock(&j->lock);
        int k = j->next++;
        pthread_mutex_unlock(&j->lock);
        if (k >= j->total)
            return NULL;
        int side = k / nn, m = k % nn;
        if (!c->tab[side])
            continue;
        float *t = malloc(2 * (size_t)c->res * (size_t)c->res * sizeof *t);
        if (!t || tabulate(c, c->dir[side][m], t)) {
            free(t);
            job_fail(j);
            continue;
        }
        c->tab[side][m] = t;
    }
}

int gn_src_cache2_new(const gn_bsdf_src *src, int nodes, int table_res, unsigned sides,
                      unsigned flags, int nthreads, gn_src_cache2 **out, gn_err *e)
{
    *out = NULL;
    if (!src->slice_new || nodes < 1 || nodes > 256 || table_res < 2 || table_res > 1024 ||
        !(sides & 3u))
        return gn_err_set(e, GN_EINVAL,
                          "anisotropic source cache: needs a source with slices, 1-256 node "
                          "cells, a table resolution of 2-1024 and a side");
    gn_src_cache2 *c = calloc(1, sizeof *c);
    if (!c)
        return gn_err_set(e, GN_ENOMEM, "anisotropic source cache: out of memory");
    c->src = *src;
    c->n = nodes;
    c->res = table_res;
    c->plain = (flags & GN_SC2_PLAIN) != 0;
    size_t nn = (size_t)(nodes + 1) * (size_t)(nodes + 1);
    int rc = 0;
    for (int side = 0; side < 2 && !rc; side++) {
        if (!(sides & (1u << side)))
            continue;
        if (!(c->tab[side] = calloc(nn, sizeof *c->tab[side])) ||
            !(c->conf[side] = malloc(nn * sizeof *c->conf[side])) ||
            !(c->dir[side] = malloc(nn * sizeof *c->dir[side]))) {
            rc = gn_err_set(e, GN_ENOMEM, "anisotropic source cache: out of memory");
            break;
        }
        for (int a = 0; a <= nodes; a++)
            for (int b = 0; b <= nodes; b++) {
                size_t m = (size_t)a * (nodes + 1) + b;
                node_dir(nodes, side, a, b, c->dir[side][m]);
                if (gn_interp_src_conf(&c->src, c->dir[side][m], &c->conf[side][m]))
                    c->conf[side][m] = 1;
            }
    }
    if (!rc) {
        if (nthreads <= 0)
            nthreads = 2; /* gn_post_team caps it */
        job j = {c, 0, 2 * (int)nn, 0, PTHREAD_MUTEX_INITIALIZER};
        gn_post_team(nthreads, worker, &j);
        pthread_mutex_destroy(&j.lock);
        if (j.fail)
            rc = gn_err_set(e, GN_ENOMEM,
                            "anisotropic source cache: a node's slice could not be tabulated");
    }
    if (rc) {
        gn_src_cache2_free(c);
        return rc;
    }
    *out = c;
    return 0;
}

void gn_src_cache2_free(gn_src_cache2 *c)
{
    if (!c)
        return;
    size_t nn = (size_t)(c->n + 1) * (size_t)(c->n + 1);
    for (int side = 0; side < 2; side++) {
        if (c->tab[side])
            for (size_t m = 0; m < nn; m++)
                free(c->tab[side][m]);
        free(c->tab[side]);
        free(c->conf[side]);
        free(c->dir[side]);
    }
    free(c);
}

size_t gn_src_cache2_bytes(const gn_src_cache2 *c)
{
    size_t nn = (size_t)(c->n + 1) * (size_t)(c->n + 1), s = sizeof *c;
    for (int side = 0; side < 2; side++)
        if (c->tab[side])
            s += nn * (2 * (size_t)c->res * (size_t)c->res * sizeof(float) + sizeof(float *) +
                       4 * sizeof(double));
    return s;
}

/* A rotation taking unit a to unit b, kept as (v = a × b, cs = a·b, k = 1/(1 + cs));
 * id: a and b equal (the identity, applied exactly). */
typedef struct rot {
    double v[3], cs, k;
    int id;
} rot;

static void rot_make(const double a[3], const double b[3], rot *r)
{
    r->v[0] = a[1] * b[2] - a[2] * b[1];
    r->v[1] = a[2] * b[0] - a[0] * b[2];
    r->v[2] = a[0] * b[1] - a[1] * b[0];
    r->cs = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    r->id = a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
    r->k = r->cs > -1 + 1e-9 ? 1 / (1 + r->cs) : 0; /* nodes are near i: never opposite */
}

/* Rodrigues: R·o = cs·o + v × o + v (v·o)/(1 + cs). */
static void rot_apply(const rot *r, const double o[3], double out[3])
{
    if (r->id) {
        memcpy(out, o, 3 * sizeof *out);
        return;
    }
    const double *v = r->v;
    double d = (v[0] * o[0] + v[1] * o[1] + v[2] * o[2]) * r->k;
    out[0] = r->cs * o[0] + (v[1] * o[2] - v[2] * o[1]) + v[0] * d;
    out[1] = r->cs * o[1] + (v[2] * o[0] - v[0] * o[2]) + v[1] * d;
    out[2] = r->cs * o[2] + (v[0] * o[1] - v[1] * o[0]) + v[2] * d;
}

/* A forward query prepared for one incident direction: up to four nodes with their
 * weights, and per node the rotations for o on i's side (rot[0][k]) and the other
 * (rot[1][k]). */
typedef struct cq {
    const gn_src_cache2 *c;
    int side, nk;
    const float *tab[4];
    double w[4], conf;
    rot rot[2][4];
} cq;

static void unit(const double v[3], double u[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    u[0] = v[0] / l;
    u[1] = v[1] / l;
    u[2] = v[2] / l;
}

/* -1: i grazing or its side not tabulated. */
static int prepare(const gn_src_cache2 *c, const double iv[3], cq *q)
{
    q->c = c;
    q->nk = 0;
    q->conf = 1;
    q->side = iv[2] < 0;
    if (iv[2] == 0 || !c->tab[q->side])
        return -1;
    double i[3], sq[2];
    unit(iv, i);
    gn_sc_disk_to_square(i[0], i[1], sq);
    int n = c->n;
    double x = sq[0] * n, y = sq[1] * n;
    x = x < 0 ? 0 : x > n ? n : x;
    y = y < 0 ? 0 : y > n ? n : y;
    int a = (int)x, b = (int)y;
    if (a > n - 1)
        a = n - 1;
    if (b > n - 1)
        b = n - 1;
    double fx = x - a, fy = y - b, cf = 0;
    double wt[4] = {(1 - fx) * (1 - fy), (1 - fx) * fy, fx * (1 - fy), fx * fy};
    double sr[3] = {-i[0], -i[1], i[2]}, st[3] = {-i[0], -i[1], -i[2]};
    for (int k = 0; k < 4; k++) {
        if (wt[k] == 0)
            continue;
        size_t m = (size_t)(a + (k >> 1)) * (n + 1) + (size_t)(b + (k & 1));
        const double *d = c->dir[q->side][m];
        int j = q->nk++;
        q->tab[j] = c->tab[q->side][m];
        q->w[j] = wt[k];
        cf += wt[k] * c->conf[q->side][m];
        double nr[3] = {-d[0], -d[1], d[2]}, nt[3] = {-d[0], -d[1], -d[2]};
        rot_make(sr, nr, &q->rot[0][j]);
        rot_make(st, nt, &q->rot[1][j]);
    }
    q->conf = cf;
    return 0;
}

/* Bilinear read of a table at the square position (u, v) of hemisphere h. */
static double table_at(int r, const float *t, int h, double u, double v)
{
    double x = u * r - 0.5, y = v * r - 0.5;
    x = x < 0 ? 0 : x > r - 1 ? r - 1 : x;
    y = y < 0 ? 0 : y > r - 1 ? r - 1 : y;
    int a = (int)x, b = (int)y;
    if (a > r - 2)
        a = r - 2;
    if (b > r - 2)
        b = r - 2;
    double fx = x - a, fy = y - b;
    const float *p = t + ((size_t)h * r + a) * r + b;
    return (1 - fx) * ((1 - fy) * p[0] + fy * p[1]) + fx * ((1 - fy) * p[r] + fy * p[r + 1]);
}

/* T(i→o) for a prepared i: the nodes' tables read at o advected, blended. */
static double blend(const cq *q, const double ov[3])
{
    if (ov[2] == 0 || q->nk == 0)
        return 0;
    double o[3];
    unit(ov, o);
    int h = o[2] < 0, tr = h != q->side;
    double f = 0;
    for (int k = 0; k < q->nk; k++) {
        double p[3], sq[2];
        if (q->c->plain)
            memcpy(p, o, sizeof p);
        else
            rot_apply(&q->rot[tr][k], o, p);
        gn_sc_disk_to_square(p[0], p[1], sq); /* across the horizon: mirrored back */
        f += q->w[k] * table_at(q->c->res, q->tab[k], h, sq[0], sq[1]);
    }
    return f;
}

static double forward(const gn_src_cache2 *c, const double i[3], const double o[3], double *cf)
{
    cq q;
    if (prepare(c, i, &q)) {
        *cf = 1;
        return 0;
    }
    *cf = q.conf;
    return blend(&q, o);
}

/* (ci·fio + co·foi) / (ci + co): the same value with the pairs swapped, bit for bit. */
static double recip(double ci, double fio, double co, double foi)
{
    return (ci * fio + co * foi) / (ci + co);
}

static double cache_eval(void *ctx, const double i[3], const double o[3])
{
    double ci, co;
    if ((i[2] > 0) != (o[2] > 0)) /* transmission; a grazing 0 falls in prepare or blend */
        return forward(ctx, i, o, &ci);
    double a = forward(ctx, i, o, &ci), b = forward(ctx, o, i, &co);
    return recip(ci, a, co, b);
}

typedef struct cslice {
    cq q;
    double i[3];
} cslice;

static void *cache_slice_new(void *ctx, const double i[3])
{
    cslice *s = malloc(sizeof *s);
    if (!s)
        return NULL;
    memcpy(s->i, i, sizeof s->i);
    if (prepare(ctx, i, &s->q)) {
        s->q.nk = 0;
        s->q.conf = 1;
    }
    return s;
}

/* The same sums as cache_eval: bitwise equal to it and to the reversed order. */
static double cache_slice_eval(void *p, const double o[3])
{
    const cslice *s = p;
    double f = blend(&s->q, o);
    if ((s->i[2] > 0) != (o[2] > 0))
        return f;
    double co, b = forward(s->q.c, o, s->i, &co);
    return recip(s->q.conf, f, co, b);
}

static void cache_slice_free(void *p)
{
    free(p);
}

void gn_src_cache2_src(gn_src_cache2 *c, gn_bsdf_src *out)
{
    out->ctx = c;
    out->eval = cache_eval;
    out->slice_new = cache_slice_new;
    out->slice_eval = cache_slice_eval;
    out->slice_free = cache_slice_free;
}
