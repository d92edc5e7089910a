/* query.c — the displacement interpolation: for an incident direction, the lobes of the
 * DSF moved along the transport plans of the mesh edge or triangle that holds it (lobe
 * centres along geodesics, σ² and masses interpolated linearly, the total mass
 * barycentric), or beyond the measured range the nearest boundary DSF advected with the
 * specular direction. Also the vector helpers the module shares, the mapping of a query
 * into a mesh frame, and lobe-set evaluation. A triangle query has two implementations:
 * tri_lobes (fast: a per-query polynomial slerp, point queries cull lobes that cannot
 * reach o before computing them) and tri_lobes_ref (the exact original, gn_ip_query_ref),
 * which the tests compare. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double gn_ip_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void gn_ip_norm(double a[3])
{
    double n = sqrt(gn_ip_dot(a, a));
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
    return atan2(sqrt(gn_ip_dot(c, c)), gn_ip_dot(a, b));
}

void gn_ip_slerp(const double a[3], const double b[3], double t, double out[3])
{
    double th = angle(a, b);
    if (th < 1e-9) {
        for (int k = 0; k < 3; k++)
            out[k] = a[k] + t * (b[k] - a[k]);
        gn_ip_norm(out);
        return;
    }
    if (th > IP_PI - 1e-6) { /* antipodal: any great circle; keep a */
        memcpy(out, a, 3 * sizeof *out);
        return;
    }
    double s = sin(th), wa = sin((1 - t) * th) / s, wb = sin(t * th) / s;
    for (int k = 0; k < 3; k++)
        out[k] = wa * a[k] + wb * b[k];
    gn_ip_norm(out);
}

void gn_ip_rot_between(const double a[3], const double b[3], double R[9])
{
    double v[3];
    cross(a, b, v);
    double s = sqrt(gn_ip_dot(v, v)), c = gn_ip_dot(a, b);
    if (s < 1e-12) {
        memset(R, 0, 9 * sizeof *R);
        R[0] = R[4] = R[8] = 1;
        if (c < 0) { /* half turn about an axis ⟂ a */
            double ax[3] = {-a[1], a[0], 0};
            if (gn_ip_dot(ax, ax) < 1e-12)
                ax[0] = 1, ax[1] = 0, ax[2] = 0;
            gn_ip_norm(ax);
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

void gn_ip_mat_apply(const double R[9], const double v[3], double out[3])
{
    double x = R[0] * v[0] + R[1] * v[1] + R[2] * v[2];
    double y = R[3] * v[0] + R[4] * v[1] + R[5] * v[2];
    double z = R[6] * v[0] + R[7] * v[1] + R[8] * v[2];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

void gn_ip_spec(const double i[3], int part, double eta, double out[3])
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
    gn_ip_norm(out);
}

double gn_ip_amp(double m, double sig)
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

double gn_ip_lobe_hemi(const double c[3], double sig, int sgn)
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

/* The visible fraction of a lobe on its part's side (sgn·z > 0): a Gaussian of width σ
 * whose centre sits at elevation e, ½·erfc(−e/(√2σ)). Used consistently for vertices and
 * queries, so the energy normalisation is exact at a vertex. */
static double vis_frac(const double c[3], double sig, int sgn)
{
    double z = sgn * c[2];
    z = z > 1 ? 1 : z < -1 ? -1 : z;
    return 0.5 * erfc(-asin(z) / (sqrt(2.0) * sig));
}

static int qs_push(ip_qset *q, const double c[3], double sig, double m, const double *o)
{
    if (!(m > 0) || !(sig > 0))
        return 0;
    q->evis += m * vis_frac(c, sig, q->sgn);
    double r = 5.5 * sig, cmin = r >= IP_PI ? -2 : cos(r);
    if (o && gn_ip_dot(c, o) < cmin)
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
    l->a = gn_ip_amp(m, sig);
    l->cmin = cmin;
    return 0;
}

/* Σ of the query's lobes at o, no mask. */
static double qset_sum(const ip_qset *q, const double o[3])
{
    double f = 0;
    for (size_t k = 0; k < q->n; k++) {
        const ip_qlobe *l = &q->l[k];
        double d = gn_ip_dot(l->c, o);
        if (d >= l->cmin)
            f += l->a * exp((d - 1) * l->k);
    }
    return f;
}

double gn_ip_qset_eval(const ip_qset *q, const double o[3])
{
    double mk = gn_ip_qset_mask(q, o);
    return mk == 0 ? 0 : mk * qset_sum(q, o);
}

/* ∫ (1 − mask)·Σ lobes dω over the hemisphere z·sgn > 0: what the support removes from
 * the lobes' own integral. Midpoint rule on a grid uniform in z and φ (equal solid angle,
 * ALB_NZ × ALB_NPH cells ≈ 0.9° × 1.4° at the horizon); outside the support only the
 * lobes' tails are left, so the coarse grid is enough. */
#define ALB_NZ 64
#define ALB_NPH 256
static double masked_out(const ip_qset *q, int sgn)
{
    double s = 0;
    for (int a = 0; a < ALB_NZ; a++) {
        double z = (a + 0.5) / ALB_NZ, r = sqrt(1 - z * z);
        for (int b = 0; b < ALB_NPH; b++) {
            double ph = 2 * IP_PI * (b + 0.5) / ALB_NPH;
            double o[3] = {r * cos(ph), r * sin(ph), sgn * z};
            double w = 1 - gn_ip_qset_mask(q, o);
            if (w > 0)
                s += w * qset_sum(q, o);
        }
    }
    return s * (2 * IP_PI) / ((double)ALB_NZ * ALB_NPH);
}

/* ------------------------------------------------------------------ support masks */

void gn_ip_sup_frame(const double c[3], double e1[3], double e2[3])
{
    double a[3] = {1, 0, 0};
    if (fabs(c[0]) > 1 - 1e-6)
        a[0] = 0, a[1] = 1;
    double d = gn_ip_dot(a, c);
    for (int k = 0; k < 3; k++)
        e1[k] = a[k] - d * c[k];
    gn_ip_norm(e1);
    cross(c, e1, e2);
}

void gn_ip_sup_polar(const double c[3], const double e1[3], const double e2[3], const double o[3],
                     double *psi, double *rho)
{
    double x = gn_ip_dot(o, e1), y = gn_ip_dot(o, e2), z = gn_ip_dot(o, c);
    *psi = atan2(y, x);
    *rho = atan2(hypot(x, y), z);
}

double gn_ip_sup_radius(const float *r, double psi)
{
    double u = (psi + IP_PI) / (2 * IP_PI) * IP_NSUP - 0.5; /* bin centres at integers */
    double fl = floor(u), t = u - fl;
    int a = (int)fl % IP_NSUP;
    if (a < 0)
        a += IP_NSUP;
    int b = (a + 1) % IP_NSUP;
    return (1 - t) * r[a] + t * r[b];
}

double gn_ip_qset_mask(const ip_qset *q, const double o[3])
{
    if (!q->son)
        return 1;
    double psi, rho;
    gn_ip_sup_polar(q->sc, q->se1, q->se2, o, &psi, &rho);
    double r = gn_ip_sup_radius(q->sr, psi);
    if (rho <= r)
        return 1;
    if (rho >= r + IP_SUP_RAMP)
        return 0;
    return 1 - (rho - r) / IP_SUP_RAMP;
}

void gn_ip_qset_free(ip_qset *q)
{
    free(q->l);
    memset(q, 0, sizeof *q);
}

/* Lobes of vertex v's DSF, rotated by R (NULL: none), masses × scale. */
static int vert_lobes(const ip_vert *v, int part, const double *R, double scale, const double *o,
                      ip_qset *q)
{
    const ip_dsf *d = &v->dsf[part];
    for (size_t k = 0; k < d->n; k++) {
        double c[3];
        if (R)
            gn_ip_mat_apply(R, d->l[k].c, c);
        else
            memcpy(c, d->l[k].c, sizeof c);
        int rc = qs_push(q, c, d->l[k].sig, d->l[k].m * scale, o);
        if (rc)
            return rc;
    }
    q->vtot += d->vtot * scale;
    return 0;
}

static double theta_of(const double v[3])
{
    double z = v[2] > 1 ? 1 : v[2] < -1 ? -1 : v[2];
    return acos(z);
}

/* ------------------------------------------------------------------ the radial profile */

void gn_ip_mesh_profile(ip_mesh *m)
{
    double sth[IP_MAXPROF] = {0}, sg[2][IP_MAXPROF] = {{0}};
    int cnt[IP_MAXPROF] = {0}, bad[2][IP_MAXPROF] = {{0}};
    int n = 0;
    for (size_t v = 0; v < m->nv; v++) {
        double th = theta_of(m->v[v].d);
        int k = 0;
        for (; k < n; k++)
            if (fabs(th - sth[k] / cnt[k]) < 1 * IP_DEG)
                break;
        if (k == n) {
            if (n == IP_MAXPROF)
                continue;
            n++;
        }
        sth[k] += th;
        cnt[k]++;
        for (int p = 0; p < 2; p++) {
            const ip_dsf *d = &m->v[v].dsf[p];
            double ev = 0;
            for (size_t j = 0; j < d->n; j++)
                ev += d->l[j].m * vis_frac(d->l[j].c, d->l[j].sig, p ? -1 : 1);
            m->v[v].evis[p] = ev;
            if (ev > 0)
                sg[p][k] += log(ev);
            else
                bad[p][k] = 1;
        }
    }
    for (int k = 0; k < n; k++) {
        m->prof_th[k] = sth[k] / cnt[k];
        for (int p = 0; p < 2; p++)
            m->prof_g[p][k] = bad[p][k] ? NAN : sg[p][k] / cnt[k];
    }
    /* sort by θ */
    for (int a = 1; a < n; a++)
        for (int b = a; b > 0 && m->prof_th[b] < m->prof_th[b - 1]; b--) {
            double t = m->prof_th[b];
            m->prof_th[b] = m->prof_th[b - 1];
            m->prof_th[b - 1] = t;
            for (int p = 0; p < 2; p++) {
                t = m->prof_g[p][b];
                m->prof_g[p][b] = m->prof_g[p][b - 1];
                m->prof_g[p][b - 1] = t;
            }
        }
    m->nprof = n;
}

/* Fritsch–Carlson slope of the profile at point k (0 where the data turn, one-sided at
 * the ends). */
static double prof_slope(const ip_mesh *m, int part, int k)
{
    int n = m->nprof;
    const double *x = m->prof_th, *y = m->prof_g[part];
    double dl = 0, dr = 0, hl = 0, hr = 0;
    if (k > 0)
        hl = x[k] - x[k - 1], dl = (y[k] - y[k - 1]) / hl;
    if (k + 1 < n)
        hr = x[k + 1] - x[k], dr = (y[k + 1] - y[k]) / hr;
    if (k == 0)
        return dr;
    if (k + 1 == n)
        return dl;
    if (dl * dr <= 0)
        return 0;
    double w1 = 2 * hr + hl, w2 = hr + 2 * hl;
    return (w1 + w2) / (w1 / dl + w2 / dr);
}

/* The profile (log total mass against θ) at th: a monotone cubic between its points, the
 * end slope beyond the last, constant before the first. NAN when unusable. */
static double prof_eval(const ip_mesh *m, int part, double th)
{
    int n = m->nprof;
    if (n < 2)
        return NAN;
    const double *x = m->prof_th, *y = m->prof_g[part];
    for (int k = 0; k < n; k++)
        if (isnan(y[k]))
            return NAN;
    if (th <= x[0])
        return y[0];
    if (th >= x[n - 1])
        return y[n - 1] + prof_slope(m, part, n - 1) * (th - x[n - 1]);
    int k = 0;
    while (k + 2 < n && x[k + 1] <= th)
        k++;
    double h = x[k + 1] - x[k], u = (th - x[k]) / h, u2 = u * u, u3 = u2 * u;
    double d0 = prof_slope(m, part, k) * h, d1 = prof_slope(m, part, k + 1) * h;
    return (2 * u3 - 3 * u2 + 1) * y[k] + (u3 - 2 * u2 + u) * d0 + (-2 * u3 + 3 * u2) * y[k + 1] +
           (u3 - u2) * d1;
}

/* Energy correction of a linear (barycentric) energy interpolation at query θq from the
 * vertices vs with weights w: exp(g(θq)) / Σ w·exp(g(θv)), the ratio of the smooth radial
 * profile to its own linear interpolation (reflectance grows convexly toward grazing,
 * which linear interpolation overshoots); beyond the measured θ it continues the
 * profile's end slope. Clamped to ×0.5–2; 1 without a profile. */
static double prof_corr(const ip_mesh *m, int part, double thq, const int *vs, const double *w,
                        int n);

/* The vertices and weights a query's lobes came from (for the energy normalisation). */
static void q_from(ip_qset *q, const int *vs, const double *w, int n)
{
    q->nfrom = n;
    for (int k = 0; k < n; k++)
        q->from[k] = vs[k], q->fromw[k] = w[k];
}

/* Scale the query's lobes so their visible energy is the barycentric energy of the source
 * vertices × the profile correction (the profile of log visible energy against θ; at a
 * vertex the factor is exactly 1). */
static void q_normalise(const ip_mesh *m, int part, const double iq[3], ip_qset *q)
{
    if (!(q->evis > 0) || q->nfrom == 0)
        return;
    double target = 0;
    for (int k = 0; k < q->nfrom; k++)
        target += q->fromw[k] * m->v[q->from[k]].evis[part];
    target *= prof_corr(m, part, theta_of(iq), q->from, q->fromw, q->nfrom);
    double f = target / q->evis;
    f = f < 0.25 ? 0.25 : f > 4 ? 4 : f;
    for (size_t k = 0; k < q->n; k++)
        q->l[k].a *= f;
    q->vtot *= f;
    q->evis *= f;
}

static double prof_corr(const ip_mesh *m, int part, double thq, const int *vs, const double *w,
                        int n)
{
    double gq = prof_eval(m, part, thq);
    if (isnan(gq))
        return 1;
    double lin = 0;
    for (int k = 0; k < n; k++) {
        double g = prof_eval(m, part, theta_of(m->v[vs[k]].d));
        if (isnan(g))
            return 1;
        lin += w[k] * exp(g);
    }
    if (!(lin > 0))
        return 1;
    double r = exp(gq) / lin;
    return r < 0.5 ? 0.5 : r > 2 ? 2 : r;
}

/* ------------------------------------------------------------------ displaced lobes */

/* The specular shift from vertex direction vd to the query iq: the minimal rotation taking
 * vd's specular direction to iq's. (A translation of the projected (x, y) instead, which
 * keeps a lobe's orientation in the surface frame, measured worse: walter-iso unmeasured
 * R rel 0.42 against 0.09.) */
static void spec_rot(const ip_mesh *m, int part, const double vd[3], const double iq[3],
                     double R[9])
{
    double a[3], b[3];
    gn_ip_spec(vd, part, m->eta, a);
    gn_ip_spec(iq, part, m->eta, b);
    gn_ip_rot_between(a, b, R);
}

/* Lobes for query iq at fraction t along edge e from vertex `from`: each plan entry's two
 * lobe centres are first moved with their vertex's specular shift to iq's specular
 * direction (spec_rot), then interpolated along the geodesic between them (a peak stays on the
 * specular direction instead of cutting the chord between two off-plane peaks), σ² and mass linear,
 * the total mass linear × the profile correction. A part missing at one end fades linearly. */
static int edge_lobes(const ip_mesh *m, const ip_edge *e, int from, double t, int part,
                      const double iq[3], const double *o, ip_qset *q)
{
    double tt = from == e->v[0] ? t : 1 - t; /* fraction from e->v[0] */
    const ip_vert *A = &m->v[e->v[0]], *B = &m->v[e->v[1]];
    const ip_dsf *da = &A->dsf[part], *db = &B->dsf[part];
    double RA[9], RB[9];
    spec_rot(m, part, A->d, iq, RA);
    spec_rot(m, part, B->d, iq, RB);
    double thq = theta_of(iq);
    (void)thq;
    if (tt <= 1e-12 || tt >= 1 - 1e-12) {
        const ip_vert *V = tt <= 1e-12 ? A : B;
        int vi = tt <= 1e-12 ? e->v[0] : e->v[1];
        double one = 1;
        q_from(q, &vi, &one, 1);
        return vert_lobes(V, part, tt <= 1e-12 ? RA : RB, 1, o, q);
    }
    double w[2] = {1 - tt, tt}, corr = 1;
    q_from(q, e->v, w, 2);
    if (da->n == 0 || db->n == 0) {
        int rc = vert_lobes(A, part, RA, corr * (1 - tt), o, q);
        return rc ? rc : vert_lobes(B, part, RB, corr * tt, o, q);
    }
    const ip_plan *p = &e->p[part];
    double vt = ((1 - tt) * da->vtot + tt * db->vtot) * corr;
    for (size_t k = 0; k < p->n; k++) {
        const ip_lobe *a = &da->l[p->e[k].a], *b = &db->l[p->e[k].b];
        double ca[3], cb[3], c[3];
        gn_ip_mat_apply(RA, a->c, ca);
        gn_ip_mat_apply(RB, b->c, cb);
        gn_ip_slerp(ca, cb, tt, c);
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

/* Triangle (A, B, C) = tri vertices 0, 1, 2 at parameters s (along AB) and t (towards C):
 * a lobe per plan entry (x, y) of AB and each entry of row x of AC (weight 1 − s) and row y
 * of BC (weight s), at geodesic(geodesic(a_x, b_y, s), c_k, t) after the specular shifts,
 * σ² = (1−s)(1−t)σa² + s(1−t)σb² + tσc², the total barycentric × the profile correction. */
static int tri_lobes_ref(const ip_mesh *m, size_t ti, double s, double t, int part,
                         const double iq[3], const double *o, ip_qset *q)
{
    const int *tv = m->tri[ti];
    const ip_vert *A = &m->v[tv[0]], *B = &m->v[tv[1]], *C = &m->v[tv[2]];
    const ip_dsf *da = &A->dsf[part], *db = &B->dsf[part], *dc = &C->dsf[part];
    const ip_edge *eab = &m->e[m->tri_e[ti][2]], *ebc = &m->e[m->tri_e[ti][0]],
                  *eac = &m->e[m->tri_e[ti][1]];
    double w[3] = {(1 - t) * (1 - s), (1 - t) * s, t}, corr = 1;
    q_from(q, tv, w, 3);
    double RA[9], RB[9], RC[9];
    spec_rot(m, part, A->d, iq, RA);
    spec_rot(m, part, B->d, iq, RB);
    spec_rot(m, part, C->d, iq, RC);
    if (da->n == 0 || db->n == 0 || dc->n == 0) { /* a part missing: blend without transport */
        const double *Rs[3] = {RA, RB, RC};
        int rc = 0;
        for (int k = 0; k < 3 && !rc; k++)
            rc = vert_lobes(&m->v[tv[k]], part, Rs[k], w[k] * corr, o, q);
        return rc;
    }
    double vt = (w[0] * da->vtot + w[1] * db->vtot + w[2] * dc->vtot) * corr;
    /* the three vertices' lobe centres after their specular shifts, once */
    double(*ra)[3] = malloc((da->n + db->n + dc->n) * sizeof *ra);
    if (!ra)
        return GN_ENOMEM;
    double(*rb)[3] = ra + da->n, (*rcc)[3] = rb + db->n;
    for (size_t k = 0; k < da->n; k++)
        gn_ip_mat_apply(RA, da->l[k].c, ra[k]);
    for (size_t k = 0; k < db->n; k++)
        gn_ip_mat_apply(RB, db->l[k].c, rb[k]);
    for (size_t k = 0; k < dc->n; k++)
        gn_ip_mat_apply(RC, dc->l[k].c, rcc[k]);
    int fromA = eab->v[0] == tv[0];
    const ip_plan *pab = &eab->p[part];
    for (size_t k = 0; k < pab->n; k++) {
        int x = fromA ? pab->e[k].a : pab->e[k].b, y = fromA ? pab->e[k].b : pab->e[k].a;
        double mxy = pab->e[k].m;
        const ip_lobe *a = &da->l[x], *b = &db->l[y];
        double pab_c[3];
        gn_ip_slerp(ra[x], rb[y], s, pab_c);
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
                gn_ip_slerp(pab_c, rcc[kc], t, pc);
                double s2 = (1 - t) * s2ab + t * c->sig * c->sig;
                int rc = qs_push(q, pc, sqrt(s2), frac * vt, o);
                if (rc) {
                    free(ra);
                    return rc;
                }
            }
        }
    }
    free(ra);
    q->vtot += vt;
    return 0;
}

/* ------------------------------------------------------------------ the fast triangle path */

/* gn_ip_slerp with one sin/cos pair: sin((1−t)θ)/sin θ = cos tθ − cos θ·sin tθ/sin θ. The
 * same branches (near-equal, antipodal); differs from it by rounding only. */
static void slerp_fast(const double a[3], const double b[3], double t, double out[3])
{
    double x[3];
    cross(a, b, x);
    double sn = sqrt(gn_ip_dot(x, x)), cs = gn_ip_dot(a, b), th = atan2(sn, cs);
    if (th < 1e-9) {
        for (int k = 0; k < 3; k++)
            out[k] = a[k] + t * (b[k] - a[k]);
        gn_ip_norm(out);
        return;
    }
    if (th > IP_PI - 1e-6) {
        memcpy(out, a, 3 * sizeof *out);
        return;
    }
    double r = 1 / sqrt(sn * sn + cs * cs); /* (sn, cs)·r = (sin θ, cos θ) exactly unit */
    double st = sin(t * th), ct = cos(t * th), wb = st / (sn * r), wa = ct - cs * r * wb;
    for (int k = 0; k < 3; k++)
        out[k] = wa * a[k] + wb * b[k];
    gn_ip_norm(out);
}

/* A slerp at one fraction t for many pairs. The point is wa·a + wb·b normalised, with
 * wa = sin((1−t)θ)/sin θ and wb = sin tθ/sin θ, so only their ratio matters: r = wb/wa for
 * t ≤ ½ (else wa/wb, the roles of a and b swapped), even in θ and so analytic in
 * u = 1 − cos θ, singular only at θ = π (u = 2). On [0, SP_UMAX] (θ ≤ 41.4°) its Chebyshev
 * interpolant at SP_N nodes, turned into a polynomial in x = 2u/SP_UMAX − 1, has an error
 * near ρ^−SP_N with ρ ≈ 30 (the singularity 15 half-widths out): < 1e-13. No atan2 or sin
 * per pair; wider pairs go to slerp_fast. */
#define SP_N 10
#define SP_UMAX 0.25
typedef struct slerp_poly {
    double t;
    int swap;       /* t > ½: the ratio is wa/wb */
    double p[SP_N]; /* r(x) = Σ p_k x^k */
} slerp_poly;

static void slerp_poly_init(slerp_poly *sp, double t)
{
    double f[SP_N], c[SP_N], T[SP_N][SP_N];
    sp->t = t;
    sp->swap = t > 0.5;
    double tr = sp->swap ? 1 - t : t; /* the ratio sin(tr·θ)/sin((1 − tr)·θ) */
    for (int j = 0; j < SP_N; j++) {
        double x = cos(IP_PI * (j + 0.5) / SP_N), u = 0.5 * SP_UMAX * (1 + x);
        double th = acos(1 - u);
        f[j] = th > 1e-9 ? sin(tr * th) / sin((1 - tr) * th) : tr / (1 - tr);
    }
    for (int k = 0; k < SP_N; k++) {
        double a = 0;
        for (int j = 0; j < SP_N; j++)
            a += f[j] * cos(IP_PI * k * (j + 0.5) / SP_N);
        c[k] = (k ? 2.0 : 1.0) / SP_N * a;
    }
    /* T_k's monomial coefficients by T_{k+1} = 2x·T_k − T_{k−1} */
    memset(T, 0, sizeof T);
    T[0][0] = 1;
    T[1][1] = 1;
    for (int k = 1; k + 1 < SP_N; k++)
        for (int i = 0; i < SP_N; i++)
            T[k + 1][i] = (i ? 2 * T[k][i - 1] : 0) - T[k - 1][i];
    for (int i = 0; i < SP_N; i++) {
        double a = 0;
        for (int k = 0; k < SP_N; k++)
            a += c[k] * T[k][i];
        sp->p[i] = a;
    }
}

static void slerp_poly_do(const slerp_poly *sp, const double a[3], const double b[3], double out[3])
{
    double u = 1 - gn_ip_dot(a, b);
    if (!(u <= SP_UMAX)) {
        slerp_fast(a, b, sp->t, out);
        return;
    }
    double x = 2 * u / SP_UMAX - 1, r = sp->p[SP_N - 1];
    for (int k = SP_N - 2; k >= 0; k--)
        r = r * x + sp->p[k];
    double wa = sp->swap ? r : 1, wb = sp->swap ? 1 : r;
    double o0 = wa * a[0] + wb * b[0], o1 = wa * a[1] + wb * b[1], o2 = wa * a[2] + wb * b[2];
    double in = 1 / sqrt(o0 * o0 + o1 * o1 + o2 * o2);
    out[0] = o0 * in;
    out[1] = o1 * in;
    out[2] = o2 * in;
}

static double chord(const double a[3], const double b[3])
{
    double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

/* 5.5² (the cut-off cap in σ) and a relative margin for the rounding of the bounds. */
#define CAP2 30.25
#define CAP2_SAFE (30.25 * (1 + 1e-9))

/* The visible fraction as vis_frac, but 1 without erfc when the centre's elevation e has
 * sin e ≥ 5.5σ (then e ≥ 5.5σ and ½erfc(−e/(√2σ)) > 1 − 2e-8), 0 when sin(−e) ≥ 8.3σ. */
static double vis_fast(const double c[3], double s2, int sgn)
{
    double z = sgn * c[2];
    if (z > 0 && z * z >= CAP2 * s2)
        return 1;
    if (z < 0 && z * z >= 69 * s2) /* e ≤ −8.3σ: ½erfc(5.87) < 1e-16 */
        return 0;
    return vis_frac(c, sqrt(s2), sgn);
}

/* qs_push for the triangle path: σ² given, the visible fraction by vis_fast, the cap's
 * cosine only for lobes that are kept, the amplitude's e^{−2/σ²} left out where it is below
 * 2^−54 (1 − it rounds to 1: the same double). */
static int qs_push_fast(ip_qset *q, const double c[3], double s2, double m, const double *o)
{
    if (!(m > 0) || !(s2 > 0))
        return 0;
    q->evis += m * vis_fast(c, s2, q->sgn);
    double sig = sqrt(s2), r = 5.5 * sig, cmin = r >= IP_PI ? -2 : cos(r);
    if (o && gn_ip_dot(c, o) < cmin)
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
    l->k = 1 / s2;
    double ex = 2 / s2 > 38 ? 0 : exp(-2 / s2);
    l->a = m / (2 * IP_PI * s2 * (1 - ex));
    l->cmin = cmin;
    return 0;
}

/* tri_lobes_ref's lobes (the same plan entries, centres, σ² and masses) computed faster:
 * the centres by slerp_poly_do, and for a point query (o given) a lobe is dropped before its
 * second slerp when it cannot reach o. Its centre pc lies on the minor arc from P (the AB
 * point) to Q (the C lobe), so in chords |o − pc| ≥ max(|o − P|, |o − Q|) − |P − Q|; when
 * that exceeds 5.5σmax (σmax² = max(σab², σc²) ≥ σ², and 5.5σ ≥ the chord of the 5.5σ
 * cap) tri_lobes_ref would cull it too. Its visible energy still counts: its mass when
 * both P and Q have sin(elevation) ≥ 5.5σ (pc's z is at least the smaller of theirs),
 * else from its centre. Values equal tri_lobes_ref's to rounding and the < 2e-8 of vis_fast
 * (tests/interp/test_interp_fastq.c). */
static int tri_lobes(const ip_mesh *m, size_t ti, double s, double t, int part, const double iq[3],
                     const double *o, ip_qset *q)
{
    const int *tv = m->tri[ti];
    const ip_vert *A = &m->v[tv[0]], *B = &m->v[tv[1]], *C = &m->v[tv[2]];
    const ip_dsf *da = &A->dsf[part], *db = &B->dsf[part], *dc = &C->dsf[part];
    const ip_edge *eab = &m->e[m->tri_e[ti][2]], *ebc = &m->e[m->tri_e[ti][0]],
                  *eac = &m->e[m->tri_e[ti][1]];
    double w[3] = {(1 - t) * (1 - s), (1 - t) * s, t};
    q_from(q, tv, w, 3);
    double RA[9], RB[9], RC[9];
    spec_rot(m, part, A->d, iq, RA);
    spec_rot(m, part, B->d, iq, RB);
    spec_rot(m, part, C->d, iq, RC);
    if (da->n == 0 || db->n == 0 || dc->n == 0) { /* a part missing: blend without transport */
        const double *Rs[3] = {RA, RB, RC};
        int rc = 0;
        for (int k = 0; k < 3 && !rc; k++)
            rc = vert_lobes(&m->v[tv[k]], part, Rs[k], w[k], o, q);
        return rc;
    }
    double vt = w[0] * da->vtot + w[1] * db->vtot + w[2] * dc->vtot;
    /* rotated centres of A, B, C, and for a point query the chords from o to C's */
    size_t nall = da->n + db->n + dc->n;
    double(*ra)[3] = malloc(nall * sizeof *ra + dc->n * sizeof(double));
    if (!ra)
        return GN_ENOMEM;
    double(*rb)[3] = ra + da->n, (*rcc)[3] = rb + db->n, *dq = (double *)(rcc + dc->n);
    for (size_t k = 0; k < da->n; k++)
        gn_ip_mat_apply(RA, da->l[k].c, ra[k]);
    for (size_t k = 0; k < db->n; k++)
        gn_ip_mat_apply(RB, db->l[k].c, rb[k]);
    for (size_t k = 0; k < dc->n; k++) {
        gn_ip_mat_apply(RC, dc->l[k].c, rcc[k]);
        dq[k] = o ? chord(o, rcc[k]) : 0;
    }
    int fromA = eab->v[0] == tv[0], sgn = q->sgn, rc = 0;
    const ip_plan *pab = &eab->p[part];
    slerp_poly sps, spt;
    slerp_poly_init(&sps, s);
    slerp_poly_init(&spt, t);
    for (size_t k = 0; k < pab->n && !rc; k++) {
        int x = fromA ? pab->e[k].a : pab->e[k].b, y = fromA ? pab->e[k].b : pab->e[k].a;
        double mxy = pab->e[k].m;
        const ip_lobe *a = &da->l[x], *b = &db->l[y];
        double P[3];
        slerp_poly_do(&sps, ra[x], rb[y], P);
        double s2ab = (1 - s) * a->sig * a->sig + s * b->sig * b->sig;
        double ifa = da->vtot / a->m, ifb = db->vtot / b->m, dp = o ? chord(o, P) : 0;
        for (int side = 0; side < 2 && !rc; side++) {
            double wside = side ? s : 1 - s;
            if (wside <= 0)
                continue;
            row_it it;
            row_begin(&it, side ? ebc : eac, side ? tv[1] : tv[0], side ? y : x, part);
            int kc;
            double mk, wm = mxy * wside * (side ? ifb : ifa) * vt;
            while (!rc && row_next(&it, &kc, &mk)) {
                const ip_lobe *c = &dc->l[kc];
                double mass = wm * mk, s2c = c->sig * c->sig;
                double s2 = (1 - t) * s2ab + t * s2c, pc[3];
                if (!(mass > 0) || !(s2 > 0))
                    continue;
                if (o) {
                    double s2max = s2ab > s2c ? s2ab : s2c;
                    double dmin = (dp > dq[kc] ? dp : dq[kc]) - chord(P, rcc[kc]);
                    if (dmin > 0 && dmin * dmin > CAP2_SAFE * s2max) { /* cannot reach o */
                        double zl = sgn * P[2] < sgn * rcc[kc][2] ? sgn * P[2] : sgn * rcc[kc][2];
                        if (zl > 0 && zl * zl >= CAP2 * s2) { /* vis_fast's 1 */
                            q->evis += mass;
                        } else {
                            slerp_poly_do(&spt, P, rcc[kc], pc);
                            q->evis += mass * vis_fast(pc, s2, sgn);
                        }
                        continue;
                    }
                }
                slerp_poly_do(&spt, P, rcc[kc], pc);
                rc = qs_push_fast(q, pc, s2, mass, o);
            }
        }
    }
    free(ra);
    if (!rc)
        q->vtot += vt;
    return rc;
}

/* Inside test and (s, t) of q in triangle ti: P = the point of arc AB on the great circle
 * through C and q; s = |AP|/|AB|, t = |Pq|/|PC|. Returns 1 when q is inside. */
static int tri_coords(const ip_mesh *m, size_t ti, const double q[3], double *s, double *t)
{
    const double *A = m->v[m->tri[ti][0]].d, *B = m->v[m->tri[ti][1]].d, *C = m->v[m->tri[ti][2]].d;
    double n1[3], n2[3], n3[3];
    cross(A, B, n1);
    cross(B, C, n2);
    cross(C, A, n3);
    double o = gn_ip_dot(n1, C) >= 0 ? 1 : -1; /* orientation */
    double eps = -1e-12;
    if (o * gn_ip_dot(n1, q) < eps || o * gn_ip_dot(n2, q) < eps || o * gn_ip_dot(n3, q) < eps)
        return 0;
    double cq[3], P[3];
    cross(C, q, cq);
    if (gn_ip_dot(cq, cq) < 1e-24) { /* q at C */
        *s = 0;
        *t = 1;
        return 1;
    }
    cross(n1, cq, P);
    gn_ip_norm(P);
    if (gn_ip_dot(P, A) + gn_ip_dot(P, B) < 0)
        for (int k = 0; k < 3; k++)
            P[k] = -P[k];
    double ab = angle(A, B), pc = angle(P, C);
    *s = ab > 0 ? angle(A, P) / ab : 0;
    *t = pc > 0 ? angle(P, q) / pc : 0;
    *s = *s < 0 ? 0 : *s > 1 ? 1 : *s;
    *t = *t < 0 ? 0 : *t > 1 ? 1 : *t;
    return 1;
}

/* Chain (isotropic) query: i has φ = 0. Outside the chain the end vertex, moved with the
 * specular direction, its mass following the profile. */
static int iso_query(const ip_mesh *m, const double i[3], int part, const double *o, ip_qset *q)
{
    double th = theta_of(i);
    size_t nv = m->nv;
    if (nv == 0)
        return 0;
    if (nv == 1 || th <= theta_of(m->v[0].d) || th >= theta_of(m->v[nv - 1].d)) {
        int vi = (nv == 1 || th <= theta_of(m->v[0].d)) ? 0 : (int)nv - 1;
        double R[9], one = 1;
        spec_rot(m, part, m->v[vi].d, i, R);
        q_from(q, &vi, &one, 1);
        return vert_lobes(&m->v[vi], part, R, 1, o, q);
    }
    size_t k = 0;
    while (k + 1 < nv - 1 && theta_of(m->v[k + 1].d) <= th)
        k++;
    double t0 = theta_of(m->v[k].d), t1 = theta_of(m->v[k + 1].d);
    return edge_lobes(m, &m->e[k], (int)k, (th - t0) / (t1 - t0), part, i, o, q);
}

/* Nearest point of the mesh to q outside it: on a boundary edge (edge index, fraction
 * from its v[0]) or a vertex (edge −1). */
static void nearest_boundary(const ip_mesh *m, const double q[3], int *edge, double *t, int *vert)
{
    double best = INFINITY;
    *edge = -1;
    *vert = 0;
    for (size_t k = 0; k < m->nv; k++) {
        double a = angle(q, m->v[k].d);
        if (a < best) {
            best = a;
            *vert = (int)k;
        }
    }
    for (size_t b = 0; b < m->nbnd; b++) {
        const ip_edge *e = &m->e[m->bnd[b]];
        const double *u = m->v[e->v[0]].d, *w = m->v[e->v[1]].d;
        double n[3], pp[3];
        cross(u, w, n);
        gn_ip_norm(n);
        double qn = gn_ip_dot(q, n);
        for (int k = 0; k < 3; k++)
            pp[k] = q[k] - qn * n[k];
        if (gn_ip_dot(pp, pp) < 1e-24)
            continue;
        gn_ip_norm(pp);
        double c1[3], c2[3];
        cross(u, pp, c1);
        cross(pp, w, c2);
        if (gn_ip_dot(c1, n) < 0 || gn_ip_dot(c2, n) < 0)
            continue;
        double a = angle(q, pp);
        if (a < best) {
            best = a;
            *edge = m->bnd[b];
            double uw = angle(u, w);
            *t = uw > 0 ? angle(u, pp) / uw : 0;
        }
    }
}

static int query_raw(const ip_mesh *m, const double i[3], int part, const double *o, int ref,
                     ip_qset *q);

/* The query's support from its source vertices' (when all of them have one): each
 * centre moved with its vertex's specular shift to iq's (as the lobes are), the centres
 * and the radii per azimuth bin averaged with the vertices' weights. */
static void q_support(const ip_mesh *m, int part, const double iq[3], ip_qset *q)
{
    q->son = 0;
    if (part != 1 || q->nfrom == 0)
        return;
    double c[3] = {0, 0, 0}, r[IP_NSUP] = {0};
    for (int k = 0; k < q->nfrom; k++) {
        const ip_vert *v = &m->v[q->from[k]];
        const ip_sup *s = &v->dsf[part].sup;
        if (!s->on)
            return;
        double R[9], cc[3];
        spec_rot(m, part, v->d, iq, R);
        gn_ip_mat_apply(R, s->c, cc);
        for (int j = 0; j < 3; j++)
            c[j] += q->fromw[k] * cc[j];
        for (int j = 0; j < IP_NSUP; j++)
            r[j] += q->fromw[k] * s->r[j];
    }
    if (!(gn_ip_dot(c, c) > 0))
        return;
    gn_ip_norm(c);
    memcpy(q->sc, c, sizeof c);
    gn_ip_sup_frame(c, q->se1, q->se2);
    for (int j = 0; j < IP_NSUP; j++)
        q->sr[j] = (float)r[j];
    q->son = 1;
}

/* The query's edge (ip_qset.ze): θe = Σ w·θe(v) / Σ w over its source vertices that have
 * lobes for the part (a vertex where the part was not measured contributes none, as in
 * the lobes), the same for an incidence carried past the measured range (it is not moved
 * with the specular shift: walter-iso's R(89°) by reciprocity was 1.08 with the shift, as
 * the advected DSFs near the horizon, divided by |cos θo|, grew, and 0.380 without it, the
 * model's 0.397); none when such a vertex has no edge (an older file). */
static void q_edge(const ip_mesh *m, int part, ip_qset *q)
{
    q->ze = 0;
    double te = 0, sw = 0;
    for (int k = 0; k < q->nfrom; k++) {
        const ip_dsf *d = &m->v[q->from[k]].dsf[part];
        if (d->n == 0 || !(q->fromw[k] > 0))
            continue;
        if (!(d->ze > 0))
            return;
        te += q->fromw[k] * acos(d->ze > 1 ? 1 : d->ze);
        sw += q->fromw[k];
    }
    if (sw > 0)
        q->ze = cos(te / sw);
}

int gn_ip_qset_edge(const ip_qset *q, const double o[3], double e[3])
{
    double az = fabs(o[2]);
    if (!(q->ze > 0) || !(az < q->ze))
        return 0;
    double r = hypot(o[0], o[1]);
    if (!(r > 0))
        return 0;
    double s = sqrt(1 - q->ze * q->ze) / r;
    e[0] = o[0] * s;
    e[1] = o[1] * s;
    e[2] = o[2] < 0 ? -q->ze : q->ze;
    return 1;
}

static int query_any(const ip_mesh *m, const double i[3], int part, const double *o, int ref,
                     ip_qset *q)
{
    q->n = 0;
    q->vtot = 0;
    q->evis = 0;
    q->nfrom = 0;
    q->sgn = part ? -1 : 1;
    q->son = 0;
    q->ze = 0;
    int rc = query_raw(m, i, part, o, ref, q);
    if (!rc) {
        q_normalise(m, part, i, q);
        q_support(m, part, i, q);
        q_edge(m, part, q);
    }
    return rc;
}

int gn_ip_query(const ip_mesh *m, const double i[3], int part, const double *o, ip_qset *q)
{
    return query_any(m, i, part, o, 0, q);
}

int gn_ip_query_ref(const ip_mesh *m, const double i[3], int part, const double *o, ip_qset *q)
{
    return query_any(m, i, part, o, 1, q);
}

static int query_raw(const ip_mesh *m, const double i[3], int part, const double *o, int ref,
                     ip_qset *q)
{
    if (!m->present || !(m->parts & (1 << part)))
        return 0;
    if (m->iso)
        return iso_query(m, i, part, o, q);
    for (size_t t = 0; t < m->ntri; t++) {
        double s, tt;
        if (tri_coords(m, t, i, &s, &tt))
            return (ref ? tri_lobes_ref : tri_lobes)(m, t, s, tt, part, i, o, q);
    }
    /* outside: the nearest boundary point's DSF, moved with the specular direction to i's,
     * its mass following the profile */
    int edge, vert;
    double t = 0;
    nearest_boundary(m, i, &edge, &t, &vert);
    if (edge < 0) {
        double R[9], one = 1;
        spec_rot(m, part, m->v[vert].d, i, R);
        q_from(q, &vert, &one, 1);
        return vert_lobes(&m->v[vert], part, R, 1, o, q);
    }
    return edge_lobes(m, &m->e[edge], m->e[edge].v[0], t, part, i, o, q);
}

int gn_ip_map(const gn_interp *ip, const double i[3], const double o[3], double ii[3], double oo[3])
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
    gn_ip_norm(u);
}

static double eval_fwd(const gn_interp *ip, const double iu[3], const double ou[3], int ref)
{
    double ii[3], oo[3];
    if (iu[2] == 0 || ou[2] == 0)
        return 0;
    int side = gn_ip_map(ip, iu, ou, ii, oo);
    int part = oo[2] > 0 ? 0 : 1;
    ip_qset q = {0};
    if (query_any(&ip->side[side], ii, part, oo, ref, &q)) {
        gn_ip_qset_free(&q);
        return 0;
    }
    double oe[3], f = gn_ip_qset_eval(&q, oo) / fabs(oo[2]);
    if (gn_ip_qset_edge(&q, oo, oe)) { /* beyond the data's edge: no more than at the edge */
        double ze = q.ze;
        gn_ip_qset_free(&q);
        if (query_any(&ip->side[side], ii, part, oe, ref, &q)) {
            gn_ip_qset_free(&q);
            return 0;
        }
        double fe = gn_ip_qset_eval(&q, oe) / ze;
        f = f < fe ? f : fe;
    }
    gn_ip_qset_free(&q);
    return f;
}

double gn_ip_eval_fwd(const gn_interp *ip, const double iu[3], const double ou[3])
{
    return eval_fwd(ip, iu, ou, 0);
}

double gn_ip_eval_fwd_ref(const gn_interp *ip, const double iu[3], const double ou[3])
{
    return eval_fwd(ip, iu, ou, 1);
}

#define CONF_DELTA (1.0 * IP_DEG) /* the confidence's core: cos⁴θ/(δ² + d²) */

double gn_ip_conf(const gn_interp *ip, const double u[3])
{
    double ii[3];
    int side = gn_ip_map(ip, u, NULL, ii, NULL);
    const ip_mesh *m = &ip->side[side];
    double best = IP_PI;
    for (size_t k = 0; k < m->nv; k++) {
        if (m->v[k].kind == 2) /* synthesized: not a measurement */
            continue;
        double a = angle(ii, m->v[k].d);
        if (a < best)
            best = a;
    }
    double c2 = u[2] * u[2];
    return c2 * c2 / (CONF_DELTA * CONF_DELTA + best * best);
}

double gn_ip_recip(double ci, double fio, double co, double foi)
{
    return (ci * fio + co * foi) / (ci + co);
}

/* Reflection is symmetrised (gn_ip_recip): the same two products in either argument
 * order, so the result is bitwise reciprocal. Transmission is the measured direction
 * only: light from i's side into the other medium (see interp.h). */
double gn_interp_eval(const gn_interp *ip, const double i[3], const double o[3])
{
    double iu[3], ou[3];
    unit(i, iu);
    unit(o, ou);
    if (iu[2] == 0 || ou[2] == 0)
        return 0;
    if ((iu[2] > 0) != (ou[2] > 0))
        return gn_ip_eval_fwd(ip, iu, ou);
    return gn_ip_recip(gn_ip_conf(ip, iu), gn_ip_eval_fwd(ip, iu, ou), gn_ip_conf(ip, ou),
                       gn_ip_eval_fwd(ip, ou, iu));
}

void gn_interp_albedo(const gn_interp *ip, const double i[3], double *R, double *T)
{
    double iu[3], ii[3];
    unit(i, iu);
    *R = *T = 0;
    if (iu[2] == 0)
        return;
    int side = gn_ip_map(ip, iu, NULL, ii, NULL);
    for (int part = 0; part < 2; part++) {
        ip_qset q = {0};
        double sum = 0;
        if (!gn_ip_query(&ip->side[side], ii, part, NULL, &q))
            for (size_t k = 0; k < q.n; k++)
                sum += q.l[k].a * gn_ip_lobe_hemi(q.l[k].c, 1 / sqrt(q.l[k].k), part ? -1 : 1);
        if (q.son)
            sum = fmax(0, sum - masked_out(&q, part ? -1 : 1));
        gn_ip_qset_free(&q);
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

gn_isym gn_interp_symmetry(const gn_interp *ip)
{
    return ip->sym;
}
