/* build.c — gn_interp_build: from measured samples to the interpolant. Weights and the
 * grazing cull, symmetry detection from the incident φ set, incident directions merged
 * within 0.5°, the per-incidence lobe fits (threads), the incident mesh of each side
 * (an isotropic θ chain or a spherical Delaunay triangulation with symmetry copies),
 * normal incidence synthesised when it was not measured, the refraction index estimated
 * from the transmission peaks (for the specular directions that the transport cost and
 * the extrapolation use), then one exact transport plan per edge and part (threads). */
#include "internal.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#define MERGE_DEG 0.5
#define SYM_TOL_DEG 2.0
/* Reflection: the mirror peak's grazing range beyond the data's last θo, out to this angle
 * from the mirror direction, filled with the edge samples' BSDF (gn_ip_fill_hole's rgraze):
 * at θi 75° the pgII data end at θo 84.6° and 4.5 % of the albedo lies beyond 85°, where
 * the lobes alone kept 58 % of it (R(75°) −2.2 %). 25°: within 1.3 % at every measured
 * θi on gen_mountain's walter-iso; 12° overshoots (+2.9 %), the lobes spill past the fill. */
#define GRAZE_R (25.0 * IP_DEG)

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static long peak_rss_kb(void)
{
    struct rusage ru;
    return getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_maxrss : 0;
}

/* ------------------------------------------------------------------ threads */

typedef struct pjob {
    size_t n, next;
    ip_job_fn fn;
    void *ctx;
    const size_t *order; /* NULL: index order */
    pthread_mutex_t mu;
} pjob;

static void *pworker(void *arg)
{
    pjob *j = arg;
    for (;;) {
        pthread_mutex_lock(&j->mu);
        size_t k = j->next++;
        pthread_mutex_unlock(&j->mu);
        if (k >= j->n)
            return NULL;
        j->fn(j->ctx, j->order ? j->order[k] : k);
    }
}

void gn_ip_parallel(size_t n, int nthreads, ip_job_fn fn, void *ctx)
{
    gn_ip_parallel_order(n, nthreads, fn, ctx, NULL);
}

void gn_ip_parallel_order(size_t n, int nthreads, ip_job_fn fn, void *ctx, const size_t *order)
{
    if (nthreads <= 1 || n <= 1) {
        for (size_t k = 0; k < n; k++)
            fn(ctx, order ? order[k] : k);
        return;
    }
    pjob j = {n, 0, fn, ctx, order, PTHREAD_MUTEX_INITIALIZER};
    pthread_t th[8];
    int nt = nthreads > 8 ? 8 : nthreads, started = 0;
    for (int k = 0; k < nt - 1; k++)
        if (pthread_create(&th[k], NULL, pworker, &j) == 0)
            started++;
    pworker(&j);
    for (int k = 0; k < started; k++)
        pthread_join(th[k], NULL);
}

/* ------------------------------------------------------------------ symmetry */

static const char *SYM_NAMES[] = {"isotropic", "quadrilateral", "bilateral", "up", "anisotropic"};

int gn_symmetry_from_name(const char *name, gn_isym *s, gn_err *e)
{
    if (name && strcmp(name, "auto") == 0) {
        *s = GN_SYM_AUTO;
        return 0;
    }
    for (int k = 0; k < 5; k++)
        if (name && strcmp(name, SYM_NAMES[k]) == 0) {
            *s = (gn_isym)k;
            return 0;
        }
    return gn_err_set(e, GN_EINVAL,
                      "interp: symmetry \"%s\": expected auto, isotropic, quadrilateral, "
                      "bilateral, up or anisotropic",
                      name ? name : "(null)");
}

const char *gn_symmetry_name(gn_isym s)
{
    return s == GN_SYM_AUTO ? "auto" : (s >= 0 && s <= 4) ? SYM_NAMES[s] : "?";
}

void gn_interp_opts_default(gn_interp_opts *o)
{
    memset(o, 0, sizeof *o);
    o->symmetry = GN_SYM_AUTO;
}

static double wrap360(double p)
{
    p = fmod(p, 360);
    return p < 0 ? p + 360 : p;
}

/* All φ within [a − tol, a + span + tol] (mod 360)? */
static int within(const double *ph, size_t n, double a, double span)
{
    for (size_t k = 0; k < n; k++) {
        double d = wrap360(ph[k] - a + SYM_TOL_DEG);
        if (d > span + 2 * SYM_TOL_DEG)
            return 0;
    }
    return 1;
}

/* Symmetry of the φ set (incidences with θ ≥ 1°) and, for BILAT, the mirror: 'x'
 * (x → −x, data in x ≥ 0 or x ≤ 0) or 'y'. */
static gn_isym detect(const double *ph, size_t n, int *axis)
{
    *axis = 'y';
    if (n == 0)
        return GN_SYM_ISO;
    int iso = 1;
    for (size_t k = 1; k < n; k++) {
        double d = wrap360(ph[k] - ph[0]);
        if (d > SYM_TOL_DEG && d < 360 - SYM_TOL_DEG)
            iso = 0;
    }
    if (iso)
        return GN_SYM_ISO;
    for (int q = 0; q < 4; q++)
        if (within(ph, n, 90.0 * q, 90))
            return GN_SYM_QUAD;
    for (int q = 0; q < 4; q++)
        if (within(ph, n, 90.0 * q, 180)) {
            *axis = (q & 1) ? 'x' : 'y';
            return GN_SYM_BILAT;
        }
    return GN_SYM_ANISO;
}

/* ------------------------------------------------------------------ incidences */

typedef struct inc {
    double d[3];
    int side;
    size_t *idx[2];
    size_t n[2], cap[2];
    ip_dsf dsf[2];
    double sse[2], ssy[2];
    size_t filled[2]; /* samples supplied in a hole at the peak, per part (hole.c) */
    int borrowed;     /* the reflection hole's peak has the widths of donor's (hole.c) */
    double donor[3];
    int hemis; /* bit 0 reflection, bit 1 transmission groups seen */
} inc;

typedef struct bctx {
    const gn_fit_data *L;
    const double (*o)[3]; /* mapped sample directions */
    inc *in;
    size_t nin;
    int nthreads; /* also for the peak fit inside a job (the one hole dominates) */
    int err;
    pthread_mutex_t mu;
} bctx;

/* The direction of a DSF's peak from its samples: the highest finite value, then the
 * solid-angle-weighted mean direction of the samples within 10° of it that reach half of
 * it (a ring of shoulders around a hole centres on the hole). 0 when there is none. */
static int peak_dir(const double (*o)[3], const double *y, const double *w, size_t n, double out[3])
{
    size_t best = n;
    for (size_t s = 0; s < n; s++)
        if (isfinite(y[s]) && (best == n || y[s] > y[best]))
            best = s;
    if (best == n || !(y[best] > 0))
        return 0;
    double c[3] = {0, 0, 0}, cmin = cos(10 * IP_DEG);
    for (size_t s = 0; s < n; s++)
        if (isfinite(y[s]) && y[s] >= 0.5 * y[best] && gn_ip_dot(o[s], o[best]) >= cmin)
            for (int k = 0; k < 3; k++)
                c[k] += w[s] * o[s][k];
    if (!(gn_ip_dot(c, c) > 0))
        return 0;
    gn_ip_norm(c);
    memcpy(out, c, sizeof c);
    return 1;
}

/* The donor search of one reflection hole (hole.c): among the other incidences on the
 * same side within DONOR_DEG, nearest first (the lower index among equals), the first
 * that sees its mirror peak. */
#define DONOR_DEG 35.0
#define DONOR_TRIES 3
typedef struct dctx {
    bctx *b;
    size_t k;
    int found;
} dctx;

static int find_donor(void *ctx, ip_donor *out)
{
    dctx *q = ctx;
    bctx *b = q->b;
    const inc *c = &b->in[q->k];
    int used[DONOR_TRIES];
    for (int t = 0; t < DONOR_TRIES; t++) {
        size_t best = b->nin;
        double bd = cos(DONOR_DEG * IP_DEG);
        for (size_t j = 0; j < b->nin; j++) {
            const inc *u = &b->in[j];
            int seen = 0;
            for (int s = 0; s < t; s++)
                seen |= used[s] == (int)j;
            double dj = gn_ip_dot(u->d, c->d);
            if (j == q->k || seen || u->side != c->side || u->n[0] < 8 || dj <= bd)
                continue;
            best = j, bd = dj;
        }
        if (best == b->nin)
            return 1;
        used[t] = (int)best;
        const inc *u = &b->in[best];
        size_t n = u->n[0];
        double(*o)[3] = malloc(n * sizeof *o), *y = malloc(n * sizeof *y),
        *w = malloc(n * sizeof *w);
        if (!o || !y || !w) {
            free(o), free(y), free(w);
            return GN_ENOMEM;
        }
        for (size_t s = 0; s < n; s++) {
            size_t j = u->idx[0][s];
            memcpy(o[s], b->o[j], sizeof o[s]);
            y[s] = b->L->s[j].y, w[s] = b->L->s[j].w;
        }
        ip_peak pk;
        gn_ip_spec(u->d, 0, 1, out->spec);
        int rc = gn_ip_peak_survey(out->spec, (const double(*)[3])o, y, w, n, b->nthreads, &pk);
        free(o), free(y), free(w);
        if (rc == GN_ENOMEM)
            return rc;
        if (rc == 0) {
            out->bx = pk.bx, out->by = pk.by;
            q->found = (int)best;
            return 0;
        }
    }
    return 1;
}

static void fit_job(void *ctx, size_t k)
{
    bctx *b = ctx;
    inc *c = &b->in[k / 2];
    int part = (int)(k % 2);
    size_t n = c->n[part];
    if (n == 0)
        return;
    double(*o)[3] = malloc(n * sizeof *o);
    double *y = malloc(n * sizeof *y), *w = malloc(n * sizeof *w);
    int rc = GN_ENOMEM;
    if (o && y && w) {
        for (size_t s = 0; s < n; s++) {
            size_t j = c->idx[part][s];
            memcpy(o[s], b->o[j], sizeof o[s]);
            y[s] = b->L->s[j].y;
            w[s] = b->L->s[j].w;
        }
        /* a peak hidden by the detector's shadow or missed by the scan's peak patch:
         * filled from its shoulders. Reflection: around the mirror direction. Transmission:
         * η is not known yet, so around the peak the data show (peak_dir) */
        size_t added = 0;
        rc = 0;
        /* the data's edge, before any fill: the most grazing measured |cos θo| */
        double ze = 1;
        size_t nf = 0;
        for (size_t s = 0; s < n; s++)
            if (isfinite(y[s])) {
                nf++;
                ze = fabs(o[s][2]) < ze ? fabs(o[s][2]) : ze;
            }
        if (nf == 0)
            ze = 0; /* no edge known: no cap */
        double sp[3];
        if (part == 0)
            gn_ip_spec(c->d, 0, 1, sp);
        if (part == 0 || peak_dir((const double(*)[3])o, y, w, n, sp)) {
            dctx dq = {b, k / 2, -1};
            int borrowed = 0;
            rc = gn_ip_fill_hole(sp, &o, &y, &w, &n, &added, b->nthreads, part ? 0 : GRAZE_R,
                                 part ? NULL : find_donor, &dq, &borrowed);
            c->filled[part] = added;
            if (borrowed) {
                c->borrowed = 1;
                memcpy(c->donor, b->in[dq.found].d, sizeof c->donor);
            }
        }
        ip_fit_in fi = {(const double(*)[3])o, y, w, n, part ? -1 : 1};
        ip_fit_out fo;
        if (!rc)
            rc = gn_ip_fit_dsf(&fi, &fo);
        if (!rc) {
            c->dsf[part] = fo.dsf;
            c->dsf[part].ze = ze;
            c->sse[part] = fo.sse;
            c->ssy[part] = fo.ssy;
        }
    }
    free(o);
    free(y);
    free(w);
    if (rc) {
        pthread_mutex_lock(&b->mu);
        b->err = rc;
        pthread_mutex_unlock(&b->mu);
    }
}

/* The lobe fits' order on the threads (job k: incidence k/2, part k%2), longest first so
 * the last to finish is a short one: reflection before transmission (its narrower peak
 * gets the finer quadtree and its grazing fill, hole.c), within a part the more grazing
 * incidence first, then the one with more samples. The fits write only their own slots:
 * the order changes no value. NULL when out of memory. */
typedef struct fkey {
    int part;
    double z, n;
    size_t k;
} fkey;

static int cmp_fkey(const void *a, const void *b)
{
    const fkey *x = a, *y = b;
    if (x->part != y->part)
        return x->part - y->part;
    if (x->z != y->z)
        return x->z < y->z ? -1 : 1;
    if (x->n != y->n)
        return x->n > y->n ? -1 : 1;
    return (x->k > y->k) - (x->k < y->k);
}

static size_t *fit_order(const inc *in, size_t nin)
{
    fkey *t = malloc(2 * nin * sizeof *t);
    size_t *ord = malloc(2 * nin * sizeof *ord);
    if (!t || !ord) {
        free(t);
        free(ord);
        return NULL;
    }
    for (size_t k = 0; k < 2 * nin; k++)
        t[k] = (fkey){(int)(k % 2), fabs(in[k / 2].d[2]), (double)in[k / 2].n[k % 2], k};
    qsort(t, 2 * nin, sizeof *t, cmp_fkey);
    for (size_t k = 0; k < 2 * nin; k++)
        ord[k] = t[k].k;
    free(t);
    return ord;
}

static int push_idx(inc *c, int part, size_t j)
{
    if (c->n[part] == c->cap[part]) {
        size_t nc = c->cap[part] ? 2 * c->cap[part] : 1024;
        size_t *ni = realloc(c->idx[part], nc * sizeof *ni);
        if (!ni)
            return GN_ENOMEM;
        c->idx[part] = ni;
        c->cap[part] = nc;
    }
    c->idx[part][c->n[part]++] = j;
    return 0;
}

static int copy_dsf(const ip_dsf *s, const double *M, double scale, ip_dsf *d, size_t extra)
{
    d->l = malloc((s->n + extra + 1) * sizeof *d->l);
    if (!d->l)
        return GN_ENOMEM;
    d->n = s->n;
    d->vtot = s->vtot * scale;
    d->ze = s->ze; /* a rotation about z or a mirror keeps θo; a specular shift moves the
                      peak, not the measured range */
    for (size_t k = 0; k < s->n; k++) {
        d->l[k] = s->l[k];
        d->l[k].m *= scale;
        if (M)
            gn_ip_mat_apply(M, s->l[k].c, d->l[k].c);
    }
    return 0;
}

static int add_vert(ip_mesh *m, size_t *cap, const ip_vert *v)
{
    if (m->nv == *cap) {
        size_t nc = *cap ? 2 * *cap : 16;
        ip_vert *nv = realloc(m->v, nc * sizeof *nv);
        if (!nv)
            return GN_ENOMEM;
        m->v = nv;
        *cap = nc;
    }
    m->v[m->nv++] = *v;
    return 0;
}

static double theta_of(const double v[3])
{
    double z = v[2] > 1 ? 1 : v[2] < -1 ? -1 : v[2];
    return acos(z);
}

static int cmp_theta(const void *a, const void *b)
{
    double x = theta_of(((const ip_vert *)a)->d), y = theta_of(((const ip_vert *)b)->d);
    return x < y ? -1 : x > y ? 1 : 0;
}

/* η from the transmission peaks: sin θi / sin θt of the mass centroid of the lobes
 * within a factor 2 of the highest amplitude; median over incidences with θi > 5°. */
static double estimate_eta(const ip_mesh *m)
{
    double est[256];
    int n = 0;
    for (size_t v = 0; v < m->nv && n < 256; v++) {
        const ip_dsf *d = &m->v[v].dsf[1];
        double st = sin(theta_of(m->v[v].d));
        if (d->n == 0 || m->v[v].kind != 0 || st < sin(5 * IP_DEG))
            continue;
        double amax = 0;
        for (size_t k = 0; k < d->n; k++) {
            double a = gn_ip_amp(d->l[k].m, d->l[k].sig) / fabs(d->l[k].c[2] + 1e-9);
            amax = a > amax ? a : amax;
        }
        double c[3] = {0, 0, 0};
        for (size_t k = 0; k < d->n; k++) {
            double a = gn_ip_amp(d->l[k].m, d->l[k].sig) / fabs(d->l[k].c[2] + 1e-9);
            if (a >= 0.5 * amax)
                for (int j = 0; j < 3; j++)
                    c[j] += d->l[k].m * d->l[k].c[j];
        }
        gn_ip_norm(c);
        double sto = hypot(c[0], c[1]);
        if (sto > 1e-3)
            est[n++] = st / sto;
    }
    if (n == 0)
        return 1;
    for (int a = 1; a < n; a++)
        for (int b = a; b > 0 && est[b] < est[b - 1]; b--) {
            double t = est[b];
            est[b] = est[b - 1];
            est[b - 1] = t;
        }
    double e = n % 2 ? est[n / 2] : 0.5 * (est[n / 2 - 1] + est[n / 2]);
    if (fabs(e - 1) < 0.05)
        return 1; /* undeviated (a thin sheet): the estimate's scatter, not refraction */
    return e < 0.2 ? 0.2 : e > 5 ? 5 : e;
}

static void note(gn_interp_stats *st, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#include <stdarg.h>
static void note(gn_interp_stats *st, const char *fmt, ...)
{
    if (st->nnotes >= 8)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(st->notes[st->nnotes++], sizeof st->notes[0], fmt, ap);
    va_end(ap);
}

/* One note per side on where its measured exit directions end (each DSF's edge, the
 * range over its measured incidences per part), when any ends before θo 89.9°: past it
 * f̂ is capped at its value there (query.c). */
static void note_edges(gn_interp_stats *st, const ip_mesh *m, int side)
{
    static const char *pname[2] = {"reflection", "transmission"};
    char buf[2][64] = {"", ""};
    int any = 0;
    for (int p = 0; p < 2; p++) {
        double lo = 90, hi = 0;
        for (size_t v = 0; v < m->nv; v++) {
            const ip_dsf *d = &m->v[v].dsf[p];
            if (m->v[v].kind != 0 || d->n == 0 || !(d->ze > 0))
                continue;
            double t = acos(d->ze) / IP_DEG;
            lo = t < lo ? t : lo;
            hi = t > hi ? t : hi;
        }
        if (hi > 0 && lo < 89.9) {
            any = 1;
            if (hi - lo < 0.05)
                snprintf(buf[p], sizeof buf[p], "θo %.1f° (%s)", hi, pname[p]);
            else
                snprintf(buf[p], sizeof buf[p], "θo %.1f–%.1f° (%s)", lo, hi, pname[p]);
        }
    }
    if (any)
        note(st, "%s: the data end at %s%s%s; past that f̂ is capped at its value there",
             side ? "back" : "front", buf[0], buf[0][0] && buf[1][0] ? ", " : "", buf[1]);
}

/* Synthesised vertex at direction to from vertex src: lobes rotated with the specular direction,
 * and for mirror (non-NULL) a mirrored half added (masses halved). */
static int synth_vert(const ip_mesh *m, const ip_vert *src, const double to[3],
                      const double *mirror, ip_vert *out)
{
    memset(out, 0, sizeof *out);
    memcpy(out->d, to, sizeof out->d);
    out->kind = 2;
    for (int part = 0; part < 2; part++) {
        const ip_dsf *s = &src->dsf[part];
        double a[3], b[3], R[9];
        gn_ip_spec(src->d, part, m->eta, a);
        gn_ip_spec(to, part, m->eta, b);
        gn_ip_rot_between(a, b, R);
        if (copy_dsf(s, R, mirror ? 0.5 : 1, &out->dsf[part], mirror ? s->n : 0))
            return GN_ENOMEM;
        if (mirror) {
            ip_dsf *d = &out->dsf[part];
            for (size_t k = 0; k < s->n; k++) {
                d->l[s->n + k] = d->l[k];
                gn_ip_mat_apply(mirror, d->l[k].c, d->l[s->n + k].c);
            }
            d->n = 2 * s->n;
            d->vtot = s->vtot;
        }
    }
    return 0;
}

typedef struct pctx {
    gn_interp *ip;
    size_t nside0; /* jobs of side 0: edges × 2 parts */
    int err;
    pthread_mutex_t mu;
} pctx;

static void plan_job(void *ctx, size_t k)
{
    pctx *p = ctx;
    int side = k >= p->nside0;
    size_t j = side ? k - p->nside0 : k;
    ip_mesh *m = &p->ip->side[side];
    ip_edge *e = &m->e[j / 2];
    int part = (int)(j % 2);
    const ip_vert *a = &m->v[e->v[0]], *b = &m->v[e->v[1]];
    double sa[3], sb[3];
    gn_ip_spec(a->d, part, m->eta, sa);
    gn_ip_spec(b->d, part, m->eta, sb);
    int rc = gn_ip_plan_dsf(&a->dsf[part], &b->dsf[part], sa, sb, &e->p[part]);
    if (rc) {
        pthread_mutex_lock(&p->mu);
        p->err = rc;
        pthread_mutex_unlock(&p->mu);
    }
}

/* A plan's expected cost: the product of its two lobe counts (the transport problem's
 * cells). */
static double plan_cost(const gn_interp *ip, size_t nside0, size_t k)
{
    int side = k >= nside0;
    size_t j = side ? k - nside0 : k;
    const ip_mesh *m = &ip->side[side];
    const ip_edge *e = &m->e[j / 2];
    int part = (int)(j % 2);
    return (double)m->v[e->v[0]].dsf[part].n * (double)m->v[e->v[1]].dsf[part].n;
}

typedef struct kcost {
    double c;
    size_t k;
} kcost;

static int cmp_kcost(const void *a, const void *b)
{
    const kcost *x = a, *y = b;
    if (x->c != y->c)
        return x->c < y->c ? 1 : -1; /* larger first */
    return (x->k > y->k) - (x->k < y->k);
}

/* The plan jobs 0..n) largest first (ties in index order); NULL without memory. Each job
 * writes only its own edge's plan, so the order changes no value. */
static size_t *plan_order(const gn_interp *ip, size_t n)
{
    kcost *kc = malloc((n ? n : 1) * sizeof *kc);
    size_t *ord = malloc((n ? n : 1) * sizeof *ord);
    if (!kc || !ord) {
        free(kc);
        free(ord);
        return NULL;
    }
    for (size_t k = 0; k < n; k++)
        kc[k] = (kcost){plan_cost(ip, 2 * ip->side[0].ne, k), k};
    qsort(kc, n, sizeof *kc, cmp_kcost);
    for (size_t k = 0; k < n; k++)
        ord[k] = kc[k].k;
    free(kc);
    return ord;
}

gn_interp *gn_ip_alloc(void)
{
    gn_interp *ip = calloc(1, sizeof *ip);
    if (ip)
        pthread_mutex_init(&ip->lock, NULL);
    return ip;
}

void gn_ip_mesh_free(ip_mesh *m)
{
    for (size_t v = 0; v < m->nv; v++)
        for (int p = 0; p < 2; p++)
            free(m->v[v].dsf[p].l);
    free(m->v);
    for (size_t e = 0; e < m->ne; e++)
        for (int p = 0; p < 2; p++)
            gn_ip_plan_free(&m->e[e].p[p]);
    free(m->e);
    free(m->tri);
    free(m->tri_e);
    free(m->bnd);
    memset(m, 0, sizeof *m);
}

void gn_interp_free(gn_interp *ip)
{
    if (!ip)
        return;
    for (int s = 0; s < 2; s++)
        gn_ip_mesh_free(&ip->side[s]);
    gn_ip_srcs_free(ip);
    pthread_mutex_destroy(&ip->lock);
    free(ip);
}

/* Symmetry transforms (diagonal matrices) for the copies. */
static int sym_mats(gn_isym s, int axis, double M[3][9])
{
    static const double MX[9] = {-1, 0, 0, 0, 1, 0, 0, 0, 1}, MY[9] = {1, 0, 0, 0, -1, 0, 0, 0, 1},
                        MXY[9] = {-1, 0, 0, 0, -1, 0, 0, 0, 1};
    switch (s) {
    case GN_SYM_QUAD:
        memcpy(M[0], MX, sizeof MX);
        memcpy(M[1], MY, sizeof MY);
        memcpy(M[2], MXY, sizeof MXY);
        return 3;
    case GN_SYM_BILAT: memcpy(M[0], axis == 'x' ? MX : MY, sizeof MX); return 1;
    case GN_SYM_UP: memcpy(M[0], MXY, sizeof MXY); return 1;
    default: return 0;
    }
}

/* The incident directions of one side after symmetry copies and the pole: can they be
 * triangulated? */
static int meshable(const inc *in, size_t nin, int side, gn_isym s, int axis)
{
    double(*p)[3] = malloc((4 * nin + 2) * sizeof *p);
    if (!p)
        return 0;
    size_t n = 0;
    double M[3][9];
    int nm = sym_mats(s, axis, M);
    double cm = cos(MERGE_DEG * IP_DEG);
    for (size_t k = 0; k < nin; k++) {
        if (in[k].side != side)
            continue;
        for (int t = -1; t < nm; t++) {
            double d[3];
            if (t < 0)
                memcpy(d, in[k].d, sizeof d);
            else
                gn_ip_mat_apply(M[t], in[k].d, d);
            int dup = 0;
            for (size_t j = 0; j < n && !dup; j++)
                dup = gn_ip_dot(p[j], d) > cm;
            if (!dup)
                memcpy(p[n++], d, sizeof d);
        }
    }
    int pole = 0;
    for (size_t j = 0; j < n; j++)
        pole |= p[j][2] > cm;
    if (!pole)
        p[n][0] = p[n][1] = 0, p[n][2] = 1, n++;
    int(*tri)[3] = NULL;
    size_t nt = 0;
    int rc = gn_ip_delaunay((const double(*)[3])p, n, &tri, &nt);
    free(tri);
    free(p);
    return rc == 0 && nt > 0;
}

int gn_interp_build(const gn_fit_data *d, const gn_interp_opts *o, gn_interp **out,
                    gn_interp_stats *stout, gn_err *e)
{
    double t0 = now();
    *out = NULL;
    gn_interp_opts od;
    if (!o) {
        gn_interp_opts_default(&od);
        o = &od;
    }
    if (!d || d->n == 0 || d->ngroups == 0)
        return gn_err_set(e, GN_EINVAL, "interp: no samples");
    if (!(o->grazing_cull_deg >= 0 && o->grazing_cull_deg < 90))
        return gn_err_set(e, GN_EINVAL, "interp: grazing_cull_deg %g outside [0, 90)",
                          o->grazing_cull_deg);
    if (o->symmetry < GN_SYM_AUTO || o->symmetry > GN_SYM_ANISO)
        return gn_err_set(e, GN_EINVAL, "interp: symmetry %d unknown", (int)o->symmetry);
    int nthreads = o->nthreads;
    if (nthreads <= 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        nthreads = c < 1 ? 1 : c > 8 ? 8 : (int)c;
    }
    gn_interp *ip = gn_ip_alloc();
    gn_fit_data L;
    gn_fit_data_init(&L);
    double(*om)[3] = NULL;
    inc *in = NULL;
    size_t nin = 0;
    int rc = 0;
    if (!ip)
        return gn_err_set(e, GN_ENOMEM, "interp: out of memory");
    gn_interp_stats *st = &ip->st;
    /* the samples as given when they are weighed already, else a weighed private copy */
    const gn_fit_data *D = d;
    {
        int set = 0;
        for (size_t k = 0; k < d->n && !set; k++)
            set = d->s[k].w != 1;
        if (!set) {
            L.s = malloc(d->n * sizeof *L.s);
            L.groups = malloc(d->ngroups * sizeof *L.groups);
            if (!L.s || !L.groups) {
                rc = gn_err_set(e, GN_ENOMEM, "interp: out of memory (%zu samples)", d->n);
                goto fail;
            }
            memcpy(L.s, d->s, d->n * sizeof *L.s);
            memcpy(L.groups, d->groups, d->ngroups * sizeof *L.groups);
            L.n = L.cap = d->n;
            L.ngroups = L.gcap = d->ngroups;
            if ((rc = gn_fit_data_weights(&L, 8, e)))
                goto fail;
            D = &L;
        }
    }
    /* symmetry from the incident φ of the groups (θ ≥ 1° on the side's own normal) */
    size_t ng = D->ngroups;
    double *ph = malloc((ng + 1) * sizeof *ph);
    if (!ph) {
        rc = gn_err_set(e, GN_ENOMEM, "interp: out of memory");
        goto fail;
    }
    size_t nph = 0;
    for (size_t g = 0; g < ng; g++) {
        double th = D->groups[g].theta_i;
        double tf = th > 90 ? 180 - th : th;
        if (tf >= 1)
            ph[nph++] = D->groups[g].phi_i;
    }
    int axis = 'y';
    gn_isym det = detect(ph, nph, &axis);
    free(ph);
    gn_isym sym = o->symmetry == GN_SYM_AUTO ? det : o->symmetry;
    int iso = sym == GN_SYM_ISO;
    om = malloc(D->n * sizeof *om);
    if (!om) {
        rc = gn_err_set(e, GN_ENOMEM, "interp: out of memory");
        goto fail;
    }
    size_t culled = 0, merged = 0;
    for (int attempt = 0; attempt < 2; attempt++) {
        for (size_t k = 0; k < nin; k++)
            for (int p = 0; p < 2; p++)
                free(in[k].idx[p]);
        free(in);
        in = calloc(ng + 1, sizeof *in);
        int *g2i = malloc((ng + 1) * sizeof *g2i);
        double(*grot)[2] = malloc((ng + 1) * sizeof *grot);
        if (!in || !g2i || !grot) {
            free(g2i);
            free(grot);
            rc = gn_err_set(e, GN_ENOMEM, "interp: out of memory");
            goto fail;
        }
        nin = 0;
        merged = 0;
        double cm = cos(MERGE_DEG * IP_DEG);
        for (size_t g = 0; g < ng; g++) {
            double th = D->groups[g].theta_i, phd = D->groups[g].phi_i;
            int side = th > 90;
            double tf = side ? 180 - th : th, dir[3];
            if (iso) {
                dir[0] = sin(tf * IP_DEG);
                dir[1] = 0;
                dir[2] = cos(tf * IP_DEG);
                grot[g][0] = cos(phd * IP_DEG);
                grot[g][1] = sin(phd * IP_DEG);
            } else {
                gn_dir_from_pab(tf, phd, dir);
                grot[g][0] = 1;
                grot[g][1] = 0;
            }
            size_t k = 0;
            int hb = D->groups[g].hemisphere == 't' ? 2 : 1;
            for (; k < nin; k++)
                if (in[k].side == side && gn_ip_dot(in[k].d, dir) > cm)
                    break;
            if (k == nin) {
                memcpy(in[nin].d, dir, sizeof dir);
                in[nin].side = side;
                nin++;
            } else if (in[k].hemis & hb)
                merged++; /* a second group of the same incidence and hemisphere */
            in[k].hemis |= hb;
            g2i[g] = (int)k;
        }
        culled = 0;
        double zcut = o->grazing_cull_deg > 0 ? cos((90 - o->grazing_cull_deg) * IP_DEG) : 0;
        for (size_t j = 0; j < D->n; j++) {
            const gn_fit_sample *s = &D->s[j];
            if (s->held || !isfinite(s->y))
                continue;
            int g = s->group;
            int side = D->groups[g].theta_i > 90;
            double v[3] = {s->o[0], s->o[1], side ? -s->o[2] : s->o[2]};
            if (fabs(v[2]) <= zcut || v[2] == 0) {
                culled += fabs(v[2]) <= zcut && o->grazing_cull_deg > 0;
                continue;
            }
            double c = grot[g][0], sn = grot[g][1];
            om[j][0] = c * v[0] + sn * v[1];
            om[j][1] = -sn * v[0] + c * v[1];
            om[j][2] = v[2];
            int part = v[2] > 0 ? 0 : 1;
            if (push_idx(&in[g2i[g]], part, j)) {
                free(g2i);
                free(grot);
                rc = gn_err_set(e, GN_ENOMEM, "interp: out of memory");
                goto fail;
            }
        }
        free(g2i);
        free(grot);
        if (iso)
            break;
        int ok = 1;
        for (int side = 0; side < 2; side++) {
            int any = 0;
            for (size_t k = 0; k < nin; k++)
                any |= in[k].side == side;
            if (any && !meshable(in, nin, side, sym, axis))
                ok = 0;
        }
        if (ok)
            break;
        note(st,
             "%s incidences cannot be triangulated (fewer than 3 or one great circle): "
             "treated as isotropic",
             gn_symmetry_name(sym));
        sym = GN_SYM_ISO;
        iso = 1;
    }
    ip->sym = sym;
    st->symmetry = sym;
    if (merged)
        note(st, "%zu measured incident directions merged into others within %.1f°", merged,
             MERGE_DEG);
    if (culled)
        note(st, "%zu samples beyond θo = %.1f° culled", culled, 90 - o->grazing_cull_deg);
    /* drop incidences without samples */
    {
        size_t m = 0;
        for (size_t k = 0; k < nin; k++)
            if (in[k].n[0] + in[k].n[1] > 0)
                in[m++] = in[k];
            else
                free(in[k].idx[0]), free(in[k].idx[1]);
        nin = m;
    }
    if (nin == 0) {
        rc = gn_err_set(e, GN_EINVAL, "interp: no usable samples (all held out or culled)");
        goto fail;
    }
    /* lobe fits */
    double tl = now();
    {
        bctx b = {D, (const double(*)[3])om, in, nin, nthreads, 0, PTHREAD_MUTEX_INITIALIZER};
        size_t *ford = fit_order(in, nin);
        if (!ford) {
            rc = gn_err_set(e, GN_ENOMEM, "interp: out of memory (lobe fit)");
            goto fail;
        }
        gn_ip_parallel_order(2 * nin, nthreads, fit_job, &b, ford);
        free(ford);
        if (b.err) {
            rc = gn_err_set(e, b.err, "interp: out of memory (lobe fit)");
            goto fail;
        }
    }
    st->seconds_lobes = now() - tl;
    if (o->progress)
        o->progress(o->progress_ctx, "lobes", 1);
    double tm = now();
    double sse = 0, ssy = 0;
    for (size_t k = 0; k < nin; k++)
        for (int p = 0; p < 2; p++)
            sse += in[k].sse[p], ssy += in[k].ssy[p];
    st->fit_rel_rms = ssy > 0 ? sqrt(sse / ssy) : 0;
    {
        static const char *what[2] = {"the specular peak in the detector's shadow",
                                      "the transmission peak in a hole of the scan"};
        for (int p = 0; p < 2; p++) {
            size_t nf = 0, nh = 0;
            for (size_t k = 0; k < nin; k++)
                if (in[k].filled[p])
                    nf++, nh += in[k].filled[p];
            if (nf)
                note(st,
                     "%zu incidences: %s, filled with %zu samples "
                     "of a local peak fit to its shoulders",
                     nf, what[p], nh);
        }
        for (size_t k = 0; k < nin; k++)
            if (in[k].borrowed)
                note(st,
                     "%s θi %.1f°: the peak is narrower than the detector's shadow; its widths "
                     "are those seen at θi %.1f°",
                     in[k].side ? "back" : "front", theta_of(in[k].d) / IP_DEG,
                     theta_of(in[k].donor) / IP_DEG);
    }
    st->nincident = nin;
    /* meshes */
    for (int side = 0; side < 2; side++) {
        ip_mesh *m = &ip->side[side];
        size_t cap = 0;
        for (size_t k = 0; k < nin; k++) {
            if (in[k].side != side)
                continue;
            ip_vert v;
            memset(&v, 0, sizeof v);
            memcpy(v.d, in[k].d, sizeof v.d);
            v.dsf[0] = in[k].dsf[0];
            v.dsf[1] = in[k].dsf[1];
            in[k].dsf[0].l = in[k].dsf[1].l = NULL;
            if (v.dsf[0].n)
                m->parts |= 1;
            if (v.dsf[1].n)
                m->parts |= 2;
            if ((rc = add_vert(m, &cap, &v))) {
                free(v.dsf[0].l);
                free(v.dsf[1].l);
                gn_err_set(e, rc, "interp: out of memory");
                goto fail;
            }
            double th = theta_of(v.d) / IP_DEG;
            if (th > st->theta_i_max_deg)
                st->theta_i_max_deg = th;
        }
        if (m->nv == 0)
            continue;
        m->present = 1;
        m->iso = iso;
        m->eta = estimate_eta(m);
        double tmax = 0;
        for (size_t v = 0; v < m->nv; v++)
            tmax = fmax(tmax, theta_of(m->v[v].d));
        m->theta_max = tmax;
        double cm = cos(MERGE_DEG * IP_DEG);
        if (iso) {
            qsort(m->v, m->nv, sizeof *m->v, cmp_theta);
            if (m->v[0].d[2] < cm) {
                static const double MXm[9] = {-1, 0, 0, 0, 1, 0, 0, 0, 1};
                double pole[3] = {0, 0, 1};
                ip_vert nv;
                if ((rc = synth_vert(m, &m->v[0], pole, MXm, &nv)) ||
                    (rc = add_vert(m, &cap, &nv))) {
                    gn_err_set(e, GN_ENOMEM, "interp: out of memory");
                    goto fail;
                }
                qsort(m->v, m->nv, sizeof *m->v, cmp_theta);
                st->synthesized_normal = 1;
                note(st,
                     "%s side: normal incidence not measured: the %.1f° DSF rotated to it "
                     "and mirrored",
                     side ? "back" : "front", theta_of(m->v[1].d) / IP_DEG);
            }
            m->ne = m->nv - 1;
            m->e = calloc(m->ne + 1, sizeof *m->e);
            if (!m->e) {
                rc = gn_err_set(e, GN_ENOMEM, "interp: out of memory");
                goto fail;
            }
            for (size_t k = 0; k < m->ne; k++)
                m->e[k].v[0] = (int)k, m->e[k].v[1] = (int)k + 1;
        } else {
            double M[3][9];
            int nm = sym_mats(sym, axis, M);
            size_t nmeas = m->nv;
            for (size_t k = 0; k < nmeas; k++)
                for (int t = 0; t < nm; t++) {
                    double dd[3];
                    gn_ip_mat_apply(M[t], m->v[k].d, dd);
                    int dup = 0;
                    for (size_t j = 0; j < m->nv && !dup; j++)
                        dup = gn_ip_dot(m->v[j].d, dd) > cm;
                    if (dup)
                        continue;
                    ip_vert nv;
                    memset(&nv, 0, sizeof nv);
                    memcpy(nv.d, dd, sizeof dd);
                    nv.kind = 1;
                    for (int p = 0; p < 2; p++)
                        if (copy_dsf(&m->v[k].dsf[p], M[t], 1, &nv.dsf[p], 0)) {
                            rc = gn_err_set(e, GN_ENOMEM, "interp: out of memory");
                            goto fail;
                        }
                    if ((rc = add_vert(m, &cap, &nv))) {
                        gn_err_set(e, GN_ENOMEM, "interp: out of memory");
                        goto fail;
                    }
                }
            int pole = 0;
            size_t near = 0;
            for (size_t j = 0; j < m->nv; j++) {
                pole |= m->v[j].d[2] > cm;
                if (m->v[j].d[2] > m->v[near].d[2])
                    near = j;
            }
            if (!pole) {
                double pd[3] = {0, 0, 1};
                ip_vert nv;
                if ((rc = synth_vert(m, &m->v[near], pd, NULL, &nv)) ||
                    (rc = add_vert(m, &cap, &nv))) {
                    gn_err_set(e, GN_ENOMEM, "interp: out of memory");
                    goto fail;
                }
                st->synthesized_normal = 1;
                note(st,
                     "%s side: normal incidence not measured: the nearest DSF (θ %.1f°) "
                     "shifted to it",
                     side ? "back" : "front", theta_of(m->v[near].d) / IP_DEG);
            }
            double(*pts)[3] = malloc(m->nv * sizeof *pts);
            if (!pts) {
                rc = gn_err_set(e, GN_ENOMEM, "interp: out of memory");
                goto fail;
            }
            for (size_t j = 0; j < m->nv; j++)
                memcpy(pts[j], m->v[j].d, sizeof pts[j]);
            rc = gn_ip_delaunay((const double(*)[3])pts, m->nv, &m->tri, &m->ntri);
            free(pts);
            if (rc) {
                gn_err_set(e, rc, "interp: triangulation of %zu incident directions failed", m->nv);
                goto fail;
            }
            int ok;
            size_t h;
            if ((rc = gn_ip_mesh_edges(m, &ok, &h))) {
                gn_err_set(e, rc, "interp: out of memory");
                goto fail;
            }
            if (!ok)
                note(st, "%s mesh: V %zu E %zu T %zu h %zu break E = 3V-3-h, T = 2V-2-h",
                     side ? "back" : "front", m->nv, m->ne, m->ntri, h);
        }
        st->nvertices += m->nv;
        st->nedges += m->ne;
        st->ntriangles += m->ntri;
        for (size_t v = 0; v < m->nv; v++)
            st->nlobes += m->v[v].dsf[0].n + m->v[v].dsf[1].n;
    }
    st->seconds_mesh = now() - tm;
    double tp = now();
    {
        pctx p = {ip, 2 * ip->side[0].ne, 0, PTHREAD_MUTEX_INITIALIZER};
        size_t np = 2 * (ip->side[0].ne + ip->side[1].ne);
        size_t *ord = plan_order(ip, np); /* NULL (no memory): index order, same result */
        gn_ip_parallel_order(np, nthreads, plan_job, &p, ord);
        free(ord);
        if (p.err) {
            rc = gn_err_set(e, p.err, "interp: out of memory (transport plans)");
            goto fail;
        }
    }
    st->seconds_plans = now() - tp;
    if (o->progress)
        o->progress(o->progress_ctx, "plans", 1);
    for (int side = 0; side < 2; side++) {
        ip_mesh *m = &ip->side[side];
        if (!m->present)
            continue;
        gn_ip_mesh_profile(m);
        if (m->theta_max < 89.9 * IP_DEG)
            note(st,
                 "%s: beyond θi %.1f° extrapolated: nearest boundary DSF moved with the "
                 "mirror/refracted direction (η %.3f), energy on the θ profile's end slope",
                 side ? "back" : "front", m->theta_max / IP_DEG, m->eta);
        note_edges(st, m, side);
    }
    st->seconds = now() - t0;
    st->peak_rss_kb = peak_rss_kb();
    if (stout)
        *stout = *st;
    for (size_t k = 0; k < nin; k++)
        for (int p = 0; p < 2; p++)
            free(in[k].idx[p]), free(in[k].dsf[p].l);
    free(in);
    free(om);
    gn_fit_data_free(&L);
    *out = ip;
    return 0;
fail:
    for (size_t k = 0; k < nin; k++)
        for (int p = 0; p < 2; p++)
            free(in[k].idx[p]), free(in[k].dsf[p].l);
    free(in);
    free(om);
    gn_fit_data_free(&L);
    gn_interp_free(ip);
    return rc ? rc : GN_EINVAL;
}
