/* query.c — the displacement interpolation: for an incident direction, the lobes of the
 * DSF moved along the transport plans of the mesh edge or triangle that holds it (lobe
 * centres along geodesics, σ² and masses interpolated linearly, the total mass
 * barycentric), or beyond the measured range the nearest boundary DSF advected with the
 * specular direction. Also the vector helpers the module shares, the mapping of a query
 * into a mesh frame, and lobe-set evaluation. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double ip_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void ip_norm(double a[3])
{
    double n = sqrt(ip_dot(a, a));
    if (n > 0) {
        a[0] /= n;
        a[1] /= n;
        a[2] /= n;
    }
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double angle(const double a[3], const double b[3])
{
    double c[3];
    cross(a, b, c);
    return atan2(sqrt(ip_dot(c, c)), ip_dot(a, b));
}

void ip_slerp(const double a[3], const double b[3], double t, double out[3])
{
    double th = angle(a, b);
    if (th < 1e-9) {
        for (int k = 0; k < 3; k++)
            out[k] = a[k] + t * (b[k] - a[k]);
        ip_norm(out);
        return;
    }
    if (th > IP_PI - 1e-6) { /* antipodal: any great circle; keep a */
        memcpy(out, a, 3 * sizeof *out);
        return;
    }
    double s = sin(th), wa = sin((1 - t) * th) / s, wb = sin(t * th) / s;
    for (int k = 0; k < 3; k++)
        out[k] = wa * a[k] + wb * b[k];
    ip_norm(out);
}

void ip_rot_between(const double a[3], const double b[3], double R[9])
{
    double v[3];
    cross(a, b, v);
    double s = sqrt(ip_dot(v, v)), c = ip_dot(a, b);
    if (s < 1e-12) {
        memset(R, 0, 9 * sizeof *R);
        R[0] = R[4] = R[8] = 1;
        if (c < 0) { /* half turn about an axis ⟂ a */
            double ax[3] = {-a[1], a[0], 0};
            if (ip_dot(ax, ax) < 1e-12)
                ax[0] = 1, ax[1] = 0, ax[2] = 0;
            ip_norm(ax);
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    R[3 * i + j] = 2 * ax[i] * ax[j] - (i == j);
        }
        return;
    }
    double k[3] = {v[0] / s, v[1] / s, v[2] / s}, t = 1 - c;
    R[0] = c + k[0] * k[0] * t;
    R[1] = k[0] * k[1] * t - k[2] * s;
    R[2] = k[0] * k[2] * t + k[1] * s;
    R[3] = k[1] * k[0] * t + k[2] * s;
    R[4] = c + k[1] * k[1] * t;
    R[5] = k[1] * k[2] * t - k[0] * s;
    R[6] = k[2] * k[0] * t - k[1] * s;
    R[7] = k[2] * k[1] * t + k[0] * s;
    R[8] = c + k[2] * k[2] * t;
}

void ip_mat_apply(const double R[9], const double v[3], double out[3])
{
    double x = R[0] * v[0] + R[1] * v[1] + R[2] * v[2];
    double y = R[3] * v[0] + R[4] * v[1] + R[5] * v[2];
    double z = R[6] * v[0] + R[7] * v[1] + R[8] * v[2];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

void ip_spec(const double i[3], int part, double eta, double out[3])
{
    if (part == 0) {
        out[0] = -i[0];
        out[1] = -i[1];
        out[2] = i[2];
        return;
    }
    double s2 = (i[0] * i[0] + i[1] * i[1]) / (eta * eta);
    if (s2 > 1)
        s2 = 1;
    out[0] = -i[0] / eta;
    out[1] = -i[1] / eta;
    out[2] = -sqrt(1 - s2);
    ip_norm(out);
}

double ip_amp(double m, double sig)
{
    double s2 = sig * sig;
    return m / (2 * IP_PI * s2 * (1 - exp(-2 / s2)));
}

/* Fraction of the circle at angular distance r from a centre of elevation e that lies
 * above the horizon. */
static double above(double e, double r)
{
    double tr = tan(r);
    if (fabs(tr) < 1e-300)
        return e >= 0 ? 1 : 0;
    double x = -tan(e) / tr; /* also for r > 90° (tan r < 0) */
    if (x <= -1)
        return 1;
    if (x >= 1)
        return 0;
    return acos(x) / IP_PI;
}

double ip_lobe_hemi(const double c[3], double sig, int sgn)
{
    double cz = sgn * c[2];
    cz = cz > 1 ? 1 : cz < -1 ? -1 : cz;
    double e = asin(cz), k = 1 / (sig * sig);
    double U = 9 * sig < IP_PI ? 9 * sig : IP_PI;
    double cuts[3] = {0, fabs(e) < U ? fabs(e) : U, U};
    double sum = 0;
    for (int p = 0; p < 2; p++) {
        double a = cuts[p], b = cuts[p + 1];
        if (b <= a)
            continue;
        int n = 64;
        double h = (b - a) / n;
        for (int j = 0; j <= n; j++) {
            double r = a + j * h, wj = (j == 0 || j == n) ? 1 : (j & 1) ? 4 : 2;
            sum += wj * h / 3 * sin(r) * exp((cos(r) - 1) * k) * above(e, r);
        }
    }
    return 2 * IP_PI * sum;
}

/* ------------------------------------------------------------------ lobe sets */

static int qs_push(ip_qset *q, const double c[3], double sig, double m, const double *o)
{
    if (!(m > 0) || !(sig > 0))
        return 0;
    double r = 5.5 * sig, cmin = r >= IP_PI ? -2 : cos(r);
    if (o && ip_dot(c, o) < cmin)
        return 0;
    if (q->n == q->cap) {
        size_t nc = q->cap ? 2 * q->cap : 256;
        ip_qlobe *nl = realloc(q->l, nc * sizeof *nl);
        if (!nl)
            return GN_ENOMEM;
        q->l = nl;
        q->cap = nc;
    }
    ip_qlobe *l = &q->l[q->n++];
    memcpy(l->c, c, 3 * sizeof *c);
    l->k = 1 / (sig * sig);
    l->a = ip_amp(m, sig);
    l->cmin = cmin;
    return 0;
}

double ip_qset_eval(const ip_qset *q, const double o[3])
{
    double f = 0;
    for (size_t k = 0; k < q->n; k++) {
        const ip_qlobe *l = &q->l[k];
        double d = ip_dot(l->c, o);
        if (d >= l->cmin)
            f += l->a * exp((d - 1) * l->k);
    }
    return f;
}

void ip_qset_free(ip_qset *q)
{
    free(q->l);
    memset(q, 0, sizeof *q);
}

/* Lobes of vertex v's DSF, rotated by R (NULL: none), masses × scale. */
static int vert_lobes(const ip_vert *v, int part, const double *R, double scale,
                      const double *o, ip_qset *q)
{
    const ip_dsf *d = &v->dsf[part];
    for (size_t k = 0; k < d->n; k++) {
        double c[3];
        if (R)
            ip_mat_apply(R, d->l[k].c, c);
        else
            memcpy(c, d->l[k].c, sizeof c);
        int rc = qs_push(q, c, d->l[k].sig, d->l[k].m * scale, o);
        if (rc)
            return rc;
    }
    q->vtot += d->vtot * scale;
    return 0;
}

/* Lobes at fraction t along edge e from vertex `from` (the edge's v[0] or v[1]), then
 * rotated by R (NULL: none) and masses × scale. A missing part at one end fades linearly. */
static int edge_lobes(const ip_mesh *m, const ip_edge *e, int from, double t, int part,
                      const double *R, double scale, double vt_set, const double *o,
                      ip_qset *q)
{
    int fa = from == e->v[0];
    double tt = fa ? t : 1 - t; /* fraction from e->v[0] */
    const ip_vert *A = &m->v[e->v[0]], *B = &m->v[e->v[1]];
    const ip_dsf *da = &A->dsf[part], *db = &B->dsf[part];
    if (tt <= 1e-12)
        return vert_lobes(A, part, R, scale, o, q);
    if (tt >= 1 - 1e-12)
        return vert_lobes(B, part, R, scale, o, q);
    if (da->n == 0 || db->n == 0) {
        int rc = vert_lobes(A, part, R, scale * (1 - tt), o, q);
        return rc ? rc : vert_lobes(B, part, R, scale * tt, o, q);
    }
    const ip_plan *p = &e->p[part];
    double vt = (vt_set > 0 ? vt_set : (1 - tt) * da->vtot + tt * db->vtot) * scale;
    for (size_t k = 0; k < p->n; k++) {
        const ip_lobe *a = &da->l[p->e[k].a], *b = &db->l[p->e[k].b];
        double c[3];
        ip_slerp(a->c, b->c, tt, c);
        if (R)
            ip_mat_apply(R, c, c);
        double s2 = (1 - tt) * a->sig * a->sig + tt * b->sig * b->sig;
        int rc = qs_push(q, c, sqrt(s2), p->e[k].m * vt, o);
        if (rc)
            return rc;
    }
    q->vtot += vt;
    return 0;
}

/* Row x of the plan of edge e seen from vertex `from`: the entries and the lobe index at
 * the other end. */
typedef struct row_it {
    const ip_plan *p;
    int froma;
    size_t k, end;
} row_it;

static void row_begin(row_it *it, const ip_edge *e, int from, int x, int part)
{
    it->p = &e->p[part];
    it->froma = from == e->v[0];
    if (it->froma) {
        it->k = it->p->offa[x];
        it->end = it->p->offa[x + 1];
    } else {
        it->k = it->p->offb[x];
        it->end = it->p->offb[x + 1];
    }
}

static int row_next(row_it *it, int *other, double *m)
{
    if (it->k >= it->end)
        return 0;
    const ip_pent *pe = it->froma ? &it->p->e[it->k] : &it->p->e[it->p->byb[it->k]];
    it->k++;
    *other = it->froma ? pe->b : pe->a;
    *m = pe->m;
    return 1;
}

/* Triangle (A, B, C) = tri vertices 0, 1, 2 at parameters s (along AB) and t (towards C). */
static int tri_lobes(const ip_mesh *m, size_t ti, double s, double t, int part,
                     const double *o, ip_qset *q)
{
    const int *tv = m->tri[ti];
    const ip_vert *A = &m->v[tv[0]], *B = &m->v[tv[1]], *C = &m->v[tv[2]];
    const ip_dsf *da = &A->dsf[part], *db = &B->dsf[part], *dc = &C->dsf[part];
    const ip_edge *eab = &m->e[m->tri_e[ti][2]], *ebc = &m->e[m->tri_e[ti][0]],
                  *eac = &m->e[m->tri_e[ti][1]];
    double vt = (1 - t) * ((1 - s) * da->vtot + s * db->vtot) + t * dc->vtot;
    if (da->n == 0 || db->n == 0 || dc->n == 0) { /* a part missing: blend without transport */
        double w[3] = {(1 - t) * (1 - s), (1 - t) * s, t};
        int rc = 0;
        for (int k = 0; k < 3 && !rc; k++)
            rc = vert_lobes(&m->v[tv[k]], part, NULL, w[k], o, q);
        return rc;
    }
    int fromA = eab->v[0] == tv[0];
    const ip_plan *pab = &eab->p[part];
    for (size_t k = 0; k < pab->n; k++) {
        int x = fromA ? pab->e[k].a : pab->e[k].b, y = fromA ? pab->e[k].b : pab->e[k].a;
        double mxy = pab->e[k].m;
        const ip_lobe *a = &da->l[x], *b = &db->l[y];
        double pab_c[3];
        ip_slerp(a->c, b->c, s, pab_c);
        double s2ab = (1 - s) * a->sig * a->sig + s * b->sig * b->sig;
        double fa = a->m / da->vtot, fb = b->m / db->vtot;
        for (int side = 0; side < 2; side++) {
            double wside = side ? s : 1 - s;
            if (wside <= 0)
                continue;
            row_it it;
            row_begin(&it, side ? ebc : eac, side ? tv[1] : tv[0], side ? y : x, part);
            int kc;
            double mk;
            double norm = side ? fb : fa;
            while (row_next(&it, &kc, &mk)) {
                const ip_lobe *c = &dc->l[kc];
                double frac = mxy * wside * mk / norm;
                double pc[3];
                if (o) { /* cheap reach test on the enclosing cap of the three centres */
                    double cen[3] = {a->c[0] + b->c[0] + c->c[0], a->c[1] + b->c[1] + c->c[1],
                                     a->c[2] + b->c[2] + c->c[2]};
                    ip_norm(cen);
                    double rr = fmax(angle(cen, a->c), fmax(angle(cen, b->c), angle(cen, c->c)));
                    double smax = fmax(a->sig, fmax(b->sig, c->sig));
                    if (rr + 5.5 * smax < IP_PI && ip_dot(cen, o) < cos(rr + 5.5 * smax))
                        continue;
                }
                ip_slerp(pab_c, c->c, t, pc);
                double s2 = (1 - t) * s2ab + t * c->sig * c->sig;
                int rc = qs_push(q, pc, sqrt(s2), frac * vt, o);
                if (rc)
                    return rc;
            }
        }
    }
    q->vtot += vt;
    return 0;
}

/* Inside test and (s, t) of q in triangle ti: P = the point of arc AB on the great circle
 * through C and q; s = |AP|/|AB|, t = |Pq|/|PC|. Returns 1 when q is inside. */
static int tri_coords(const ip_mesh *m, size_t ti, const double q[3], double *s, double *t)
{
    const double *A = m->v[m->tri[ti][0]].d, *B = m->v[m->tri[ti][1]].d,
                 *C = m->v[m->tri[ti][2]].d;
    double n1[3], n2[3], n3[3];
    cross(A, B, n1);
    cross(B, C, n2);
    cross(C, A, n3);
    double o = ip_dot(n1, C) >= 0 ? 1 : -1; /* orientation */
    double eps = -1e-12;
    if (o * ip_dot(n1, q) < eps || o * ip_dot(n2, q) < eps || o * ip_dot(n3, q) < eps)
        return 0;
    double cq[3], P[3];
    cross(C, q, cq);
    if (ip_dot(cq, cq) < 1e-24) { /* q at C */
        *s = 0;
        *t = 1;
        return 1;
    }
    cross(n1, cq, P);
    ip_norm(P);
    if (ip_dot(P, A) + ip_dot(P, B) < 0)
        for (int k = 0; k < 3; k++)
            P[k] = -P[k];
    double ab = angle(A, B), pc = angle(P, C);
    *s = ab > 0 ? angle(A, P) / ab : 0;
    *t = pc > 0 ? angle(P, q) / pc : 0;
    *s = *s < 0 ? 0 : *s > 1 ? 1 : *s;
    *t = *t < 0 ? 0 : *t > 1 ? 1 : *t;
    return 1;
}

static double theta_of(const double v[3])
{
    double z = v[2] > 1 ? 1 : v[2] < -1 ? -1 : v[2];
    return acos(z);
}

/* Fritsch–Carlson slope of the chain's log total mass at vertex k (0 where the data
 * turn, one-sided at the ends). */
static double chain_slope(const ip_mesh *m, int part, size_t k)
{
    size_t n = m->nv;
    double dl = 0, dr = 0, hl = 0, hr = 0;
    if (k > 0) {
        hl = theta_of(m->v[k].d) - theta_of(m->v[k - 1].d);
        dl = (log(m->v[k].dsf[part].vtot) - log(m->v[k - 1].dsf[part].vtot)) / hl;
    }
    if (k + 1 < n) {
        hr = theta_of(m->v[k + 1].d) - theta_of(m->v[k].d);
        dr = (log(m->v[k + 1].dsf[part].vtot) - log(m->v[k].dsf[part].vtot)) / hr;
    }
    if (k == 0)
        return dr;
    if (k + 1 == n)
        return dl;
    if (dl * dr <= 0)
        return 0;
    double w1 = 2 * hr + hl, w2 = hr + 2 * hl;
    return (w1 + w2) / (w1 / dl + w2 / dr);
}

/* Total mass along the chain at θ: a monotone cubic (PCHIP) in log mass, which follows
 * the convex growth of reflectance toward grazing that linear interpolation overshoots;
 * beyond the last vertex the end slope continues (clamped to ×0.5–2). −1 when a mass is
 * not positive (then the edges interpolate linearly). */
static double chain_vtot(const ip_mesh *m, int part, double th)
{
    size_t n = m->nv;
    if (n < 2)
        return -1;
    for (size_t k = 0; k < n; k++)
        if (!(m->v[k].dsf[part].vtot > 0))
            return -1;
    double tl = theta_of(m->v[n - 1].d);
    if (th >= tl) {
        double v = m->v[n - 1].dsf[part].vtot, r = exp(chain_slope(m, part, n - 1) * (th - tl));
        return v * (r < 0.5 ? 0.5 : r > 2 ? 2 : r);
    }
    size_t k = 0;
    while (k + 2 < n && theta_of(m->v[k + 1].d) <= th)
        k++;
    double t0 = theta_of(m->v[k].d), t1 = theta_of(m->v[k + 1].d), h = t1 - t0;
    double x = (th - t0) / h, y0 = log(m->v[k].dsf[part].vtot),
           y1 = log(m->v[k + 1].dsf[part].vtot);
    double d0 = chain_slope(m, part, k) * h, d1 = chain_slope(m, part, k + 1) * h;
    double x2 = x * x, x3 = x2 * x;
    double y = (2 * x3 - 3 * x2 + 1) * y0 + (x3 - 2 * x2 + x) * d0 + (-2 * x3 + 3 * x2) * y1 +
               (x3 - x2) * d1;
    return exp(y);
}

/* Chain (isotropic) query: i has φ = 0. */
static int iso_query(const ip_mesh *m, const double i[3], int part, const double *o,
                     ip_qset *q)
{
    double th = theta_of(i);
    size_t nv = m->nv;
    if (nv == 0)
        return 0;
    double R[9], sp0[3], sp1[3];
    if (nv == 1 || th <= theta_of(m->v[0].d) || th >= theta_of(m->v[nv - 1].d)) {
        const ip_vert *v = th <= theta_of(m->v[0].d) ? &m->v[0] : &m->v[nv - 1];
        double scale = 1;
        if (v == &m->v[nv - 1] && nv > 1 && v->dsf[part].vtot > 0) {
            double vt = chain_vtot(m, part, th);
            if (vt > 0)
                scale = vt / v->dsf[part].vtot;
        }
        ip_spec(v->d, part, m->eta, sp0);
        ip_spec(i, part, m->eta, sp1);
        ip_rot_between(sp0, sp1, R);
        return vert_lobes(v, part, R, scale, o, q);
    }
    size_t k = 0;
    while (k + 1 < nv - 1 && theta_of(m->v[k + 1].d) <= th)
        k++;
    double t0 = theta_of(m->v[k].d), t1 = theta_of(m->v[k + 1].d);
    double t = (th - t0) / (t1 - t0);
    return edge_lobes(m, &m->e[k], (int)k, t, part, NULL, 1, chain_vtot(m, part, th), o, q);
}

/* Nearest point of the mesh to q outside it: on a boundary edge (edge index, fraction
 * from its v[0]) or a vertex (edge −1). */
static void nearest_boundary(const ip_mesh *m, const double q[3], int *edge, double *t,
                             int *vert, double p[3])
{
    double best = INFINITY;
    *edge = -1;
    *vert = 0;
    for (size_t k = 0; k < m->nv; k++) {
        double a = angle(q, m->v[k].d);
        if (a < best) {
            best = a;
            *vert = (int)k;
            memcpy(p, m->v[k].d, 3 * sizeof *p);
        }
    }
    for (size_t b = 0; b < m->nbnd; b++) {
        const ip_edge *e = &m->e[m->bnd[b]];
        const double *u = m->v[e->v[0]].d, *w = m->v[e->v[1]].d;
        double n[3], pp[3];
        cross(u, w, n);
        ip_norm(n);
        double qn = ip_dot(q, n);
        for (int k = 0; k < 3; k++)
            pp[k] = q[k] - qn * n[k];
        if (ip_dot(pp, pp) < 1e-24)
            continue;
        ip_norm(pp);
        double c1[3], c2[3];
        cross(u, pp, c1);
        cross(pp, w, c2);
        if (ip_dot(c1, n) < 0 || ip_dot(c2, n) < 0)
            continue;
        double a = angle(q, pp);
        if (a < best) {
            best = a;
            *edge = m->bnd[b];
            double uw = angle(u, w);
            *t = uw > 0 ? angle(u, pp) / uw : 0;
            memcpy(p, pp, 3 * sizeof *p);
        }
    }
}

int ip_query(const ip_mesh *m, const double i[3], int part, const double *o, ip_qset *q)
{
    q->n = 0;
    q->vtot = 0;
    if (!m->present || !(m->parts & (1 << part)))
        return 0;
    if (m->iso)
        return iso_query(m, i, part, o, q);
    for (size_t t = 0; t < m->ntri; t++) {
        double s, tt;
        if (tri_coords(m, t, i, &s, &tt))
            return tri_lobes(m, t, s, tt, part, o, q);
    }
    /* outside: the nearest boundary DSF advected with the specular direction */
    int edge, vert;
    double t = 0, p[3], sp0[3], sp1[3], R[9];
    nearest_boundary(m, i, &edge, &t, &vert, p);
    ip_spec(p, part, m->eta, sp0);
    ip_spec(i, part, m->eta, sp1);
    ip_rot_between(sp0, sp1, R);
    if (edge < 0)
        return vert_lobes(&m->v[vert], part, R, 1, o, q);
    return edge_lobes(m, &m->e[edge], m->e[edge].v[0], t, part, R, 1, -1, o, q);
}

int ip_map(const gn_interp *ip, const double i[3], const double o[3], double ii[3],
           double oo[3])
{
    int side = i[2] >= 0 ? 0 : 1;
    memcpy(ii, i, 3 * sizeof *ii);
    if (o)
        memcpy(oo, o, 3 * sizeof *oo);
    if (side) {
        ii[2] = -ii[2];
        if (o)
            oo[2] = -oo[2];
    }
    if (ip->side[side].iso) {
        double r = hypot(ii[0], ii[1]);
        if (r > 1e-300) {
            double c = ii[0] / r, s = ii[1] / r;
            ii[0] = r;
            ii[1] = 0;
            if (o) {
                double x = c * oo[0] + s * oo[1], y = -s * oo[0] + c * oo[1];
                oo[0] = x;
                oo[1] = y;
            }
        }
    }
    return side;
}

/* ------------------------------------------------------------------ the public queries */

static void unit(const double v[3], double u[3])
{
    memcpy(u, v, 3 * sizeof *u);
    ip_norm(u);
}

double gn_interp_eval(const gn_interp *ip, const double i[3], const double o[3])
{
    double iu[3], ou[3], ii[3], oo[3];
    unit(i, iu);
    unit(o, ou);
    if (iu[2] == 0 || ou[2] == 0)
        return 0;
    int side = ip_map(ip, iu, ou, ii, oo);
    int part = oo[2] > 0 ? 0 : 1;
    ip_qset q = {0};
    if (ip_query(&ip->side[side], ii, part, oo, &q)) {
        ip_qset_free(&q);
        return 0;
    }
    double f = ip_qset_eval(&q, oo) / fabs(oo[2]);
    ip_qset_free(&q);
    return f;
}

void gn_interp_albedo(const gn_interp *ip, const double i[3], double *R, double *T)
{
    double iu[3], ii[3];
    unit(i, iu);
    *R = *T = 0;
    if (iu[2] == 0)
        return;
    int side = ip_map(ip, iu, NULL, ii, NULL);
    for (int part = 0; part < 2; part++) {
        ip_qset q = {0};
        double sum = 0;
        if (!ip_query(&ip->side[side], ii, part, NULL, &q))
            for (size_t k = 0; k < q.n; k++)
                sum += q.l[k].a * ip_lobe_hemi(q.l[k].c, 1 / sqrt(q.l[k].k), part ? -1 : 1);
        ip_qset_free(&q);
        if (part)
            *T = sum;
        else
            *R = sum;
    }
}

unsigned gn_interp_parts(const gn_interp *ip)
{
    unsigned p = 0;
    if (ip->side[0].present) {
        if (ip->side[0].parts & 1)
            p |= 1u << GN_PART_RF;
        if (ip->side[0].parts & 2)
            p |= 1u << GN_PART_TF;
    }
    if (ip->side[1].present) {
        if (ip->side[1].parts & 1)
            p |= 1u << GN_PART_RB;
        if (ip->side[1].parts & 2)
            p |= 1u << GN_PART_TB;
    }
    return p;
}

gn_symmetry gn_interp_symmetry(const gn_interp *ip)
{
    return ip->sym;
}

