/* albedo.c — directional-hemispherical albedo of every basis column by deterministic
 * quadrature. For a GGX lobe, changing variables from o to the microfacet normal h turns
 * ∫ col·|cos θo| dωo into E_h[Fresnel factor · G1(o(h))] over the visible-normal
 * distribution of i (reflection: o = reflect(i, h); refraction: o = refract(i, h, η');
 * thin sheet: reflect, then mirror). In the frame stretched by (αx, αy, 1) that
 * distribution is ∝ (vs·d) on the lune {d_z ≥ 0, vs·d ≥ 0} (Heitz 2018), whatever α is:
 * the nodes follow the lobe down to α → 0. The lune is integrated in polar coordinates
 * about its pole, so both its edges are coordinate lines; where o(h) leaves its hemisphere
 * (or is totally reflected) is the zero set of quadratic forms in d, found in closed form
 * along every meridian; every piece is smooth and gets endpoint-mapped Gauss–Legendre.
 * Accuracy is stated in bsdf.h and measured in tests/bsdf/test_bsdf_energy.c. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

#define ALBEDO_NMAX 1024

/* Legendre polynomial P_n(z) (n ≥ 1) by the three-term recurrence; *dp = P_n'(z). */
static double legendre(int n, double z, double *dp)
{
    double p0 = 1.0, p1 = z;
    for (int j = 2; j <= n; j++) {
        double p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / j;
        p0 = p1;
        p1 = p2;
    }
    *dp = n * (z * p1 - p0) / (z * z - 1.0);
    return p1;
}

/* Gauss–Legendre nodes x[k] ∈ (−1,1) (ascending) and weights w[k] for n ≥ 1 points. */
static void gauss_legendre(int n, double *x, double *w)
{
    for (int k = 0; k < (n + 1) / 2; k++) {
        double z = cos(M_PI * (k + 0.75) / (n + 0.5)), dp;
        for (int it = 0; it < 100; it++) {
            double dz = legendre(n, z, &dp) / dp;
            z -= dz;
            if (fabs(dz) < 1e-15)
                break;
        }
        legendre(n, z, &dp);
        x[k] = -z;
        x[n - 1 - k] = z;
        w[k] = w[n - 1 - k] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

/* What to integrate for one lobe. */
typedef enum { ACC_REFL, ACC_WALTER, ACC_THIN } acc_kind;

/* A quadratic form dᵀMd on stretched normals d. */
typedef struct {
    double m[3][3];
} qform;

typedef struct {
    acc_kind kind;
    double i[3], vs[3]; /* i (front) and its stretched image S·i/|S·i| */
    double s[3];        /* the stretch S = diag(αx, αy, 1) */
    double eta;         /* η' = n_o/n_i for ACC_WALTER */
    double e[3], p[3];  /* lune frame: pole e = z × p, p = horizontal direction of vs */
    double lv, lmax;    /* vs = cos(lv)·p + sin(lv)·z; the lune is λ ∈ [0, lv + π/2] */
    /* validity of o(h): REFL, THIN: q[0] > 0 (nq = 1); WALTER with η' > 1: always (nq = 0);
     * WALTER with η' < 1 (tir = 1): q[0] > 0 && (lin·d < 0 || q[1] > 0) */
    int nq;
    qform q[2];
    double lin[3];
    int tir;
} lobe_ctx;

static double qf_eval(const qform *q, const double a[3], const double b[3])
{
    double r = 0.0;
    for (int j = 0; j < 3; j++)
        for (int k = 0; k < 3; k++)
            r += a[j] * q->m[j][k] * b[k];
    return r;
}

/* q += w·S N S with N = x yᵀ + y xᵀ (sym != 0) or x xᵀ (sym == 0). */
static void qf_add(qform *q, const double sc[3], const double x[3], const double y[3], int sym,
                   double w)
{
    for (int j = 0; j < 3; j++)
        for (int k = 0; k < 3; k++) {
            double v = sym ? x[j] * y[k] + y[j] * x[k] : x[j] * x[k];
            q->m[j][k] += w * sc[j] * v * sc[k];
        }
}

/* q += w·S², i.e. w·|H|² for H = S·d. */
static void qf_add_identity(qform *q, const double sc[3], double w)
{
    for (int j = 0; j < 3; j++)
        q->m[j][j] += w * sc[j] * sc[j];
}

/* Roots in [0, π) of A cos²t + 2B sin t cos t + C sin²t (= P + R cos(2t − τ)); returns
 * their number (0, or 2 when the form changes sign). */
static int trig_roots(double A, double B, double C, double r[2])
{
    double P = 0.5 * (A + C), X = 0.5 * (A - C), R = hypot(X, B);
    if (!(R > fabs(P)))
        return 0;
    double tau = atan2(B, X), d = acos(-P / R);
    for (int k = 0; k < 2; k++) {
        double t = 0.5 * (tau + (k ? -d : d));
        t = fmod(t, M_PI);
        if (t < 0.0)
            t += M_PI;
        r[k] = t;
    }
    return 2;
}

/* Meridian λ of the lune: m(λ) = cos λ·p + sin λ·z. */
static void meridian(const lobe_ctx *L, double lam, double m[3])
{
    double c = cos(lam), sn = sin(lam);
    v3_set(m, c * L->p[0], c * L->p[1], sn);
}

/* Nonzero if the stretched normal d gives a valid o (consistent with the forms). */
static int valid_at(const lobe_ctx *L, const double d[3])
{
    if (L->tir)
        return qf_eval(&L->q[0], d, d) > 0.0 &&
               (v3_dot(L->lin, d) < 0.0 || qf_eval(&L->q[1], d, d) > 0.0);
    for (int k = 0; k < L->nq; k++)
        if (!(qf_eval(&L->q[k], d, d) > 0.0))
            return 0;
    return 1;
}

/* Integrand at the stretched normal d (0 where o(h) does not exist). */
static void integrand(const lobe_ctx *L, const double d[3], double val[2])
{
    double h[3] = { L->s[0] * d[0], L->s[1] * d[1], d[2] }, o[3];
    val[0] = val[1] = 0.0;
    if (v3_normalize(h) == 0.0)
        return;
    double ih = v3_dot(L->i, h);
    if (!(ih > 0.0))
        return;
    if (ih > 1.0)
        ih = 1.0;
    double ax = L->s[0], ay = L->s[1];
    if (L->kind == ACC_WALTER) {
        if (!refract_dir(L->i, h, L->eta, o) || !(o[2] < 0.0))
            return;
        double cf = L->eta > 1.0 ? ih : fmin(1.0, -v3_dot(o, h));
        val[0] = schlick_1m(cf) * gn_ggx_g1(o, ax, ay);
        return;
    }
    reflect_dir(L->i, h, o);
    if (!(o[2] > 0.0))
        return;
    double g = gn_ggx_g1(o, ax, ay);
    if (L->kind == ACC_REFL) {
        val[0] = g;
        val[1] = g * schlick_pow5(ih);
    } else {
        val[0] = g * schlick_1m(ih);
    }
}

/* Insert x into the sorted list v[0..*n) if it lies strictly inside (lo, hi). */
static void add_break(double *v, int *n, double x, double lo, double hi)
{
    if (!(x > lo && x < hi))
        return;
    int k = (*n)++;
    while (k > 0 && v[k - 1] > x) {
        v[k] = v[k - 1];
        k--;
    }
    v[k] = x;
}

/* n-point Gauss–Legendre on [a, b] after the endpoint map x = a + (b−a)(3u² − 2u³), which
 * makes square-root behaviour at either end (total internal reflection edges, tangent
 * boundaries) smooth: node k has abscissa xs[k] and weight ws[k]. */
static void mapped_nodes(double a, double b, int n, const double *gx, const double *gw,
                         double *xs, double *ws)
{
    for (int k = 0; k < n; k++) {
        double u = 0.5 * (gx[k] + 1.0);
        xs[k] = a + (b - a) * u * u * (3.0 - 2.0 * u);
        ws[k] = 0.5 * gw[k] * (b - a) * 6.0 * u * (1.0 - u);
    }
}

/* Breakpoints along t ∈ [0, π] of meridian m (all zeros of the validity forms). */
static int inner_breaks(const lobe_ctx *L, const double m[3], double *br)
{
    int nb = 0;
    double r[2];
    br[nb++] = 0.0;
    int nforms = L->tir ? 2 : L->nq;
    for (int k = 0; k < nforms; k++) {
        const qform *q = &L->q[k];
        int nr = trig_roots(qf_eval(q, L->e, L->e), qf_eval(q, L->e, m), qf_eval(q, m, m), r);
        for (int j = 0; j < nr; j++)
            add_break(br, &nb, r[j], 0.0, M_PI);
    }
    if (L->tir) {
        double t = atan2(-v3_dot(L->lin, L->e), v3_dot(L->lin, m));
        t = fmod(t, M_PI);
        if (t < 0.0)
            t += M_PI;
        add_break(br, &nb, t, 0.0, M_PI);
    }
    br[nb++] = M_PI;
    return nb;
}

/* Breakpoints along λ ∈ [0, λmax]: where a validity form becomes tangent to a meridian
 * (its discriminant A·C(λ) − B(λ)² changes sign), so that pieces appear or vanish only
 * at interval ends. */
static int outer_breaks(const lobe_ctx *L, double *br)
{
    int nb = 0;
    double z[3] = { 0.0, 0.0, 1.0 }, r[2];
    br[nb++] = 0.0;
    int nforms = L->tir ? 2 : L->nq;
    for (int k = 0; k < nforms; k++) {
        const qform *q = &L->q[k];
        double A = qf_eval(q, L->e, L->e), b1 = qf_eval(q, L->e, L->p), b2 = qf_eval(q, L->e, z);
        double mpp = qf_eval(q, L->p, L->p), mpz = qf_eval(q, L->p, z), mzz = qf_eval(q, z, z);
        int nr = trig_roots(A * mpp - b1 * b1, A * mpz - b1 * b2, A * mzz - b2 * b2, r);
        for (int j = 0; j < nr; j++)
            add_break(br, &nb, r[j], 0.0, L->lmax);
    }
    br[nb++] = L->lmax;
    return nb;
}

/* E_h[...] over the visible normals of L->i, written over stretched normals d:
 * (2/(π(1 + vs_z)))·∫_lune g(h(d))·(vs·d) dω_d, the lune {d_z ≥ 0, vs·d ≥ 0} in polar
 * coordinates about its pole e: d = cos t·e + sin t·m(λ), dω = sin t dt dλ,
 * vs·d = sin t·cos(λ − λv). Along every meridian the validity boundaries are zeros of
 * quadratic (and one linear) forms in d, found in closed form, so each piece is smooth
 * and gets mapped Gauss–Legendre; along λ the tangencies are split the same way. */
static void vndf_quadrature(const lobe_ctx *L, int n, const double *gx, const double *gw,
                            double *work, double out[2])
{
    double ob[8], ib[12], m[3], d[3], val[2];
    double *xs = work, *ws = xs + n, *ts = ws + n, *wt = ts + n; /* 4n scratch doubles */
    int no = outer_breaks(L, ob);
    double s0 = 0.0, s1 = 0.0;
    for (int a = 0; a + 1 < no; a++) {
        mapped_nodes(ob[a], ob[a + 1], n, gx, gw, xs, ws);
        for (int k = 0; k < n; k++) {
            double lam = xs[k], wl = ws[k] * cos(lam - L->lv);
            meridian(L, lam, m);
            int ni = inner_breaks(L, m, ib);
            for (int b = 0; b + 1 < ni; b++) {
                double tm = 0.5 * (ib[b] + ib[b + 1]), ct = cos(tm), st = sin(tm);
                for (int j = 0; j < 3; j++)
                    d[j] = ct * L->e[j] + st * m[j];
                if (!(ib[b + 1] > ib[b]) || !valid_at(L, d))
                    continue;
                mapped_nodes(ib[b], ib[b + 1], n, gx, gw, ts, wt);
                for (int q = 0; q < n; q++) {
                    ct = cos(ts[q]);
                    st = sin(ts[q]);
                    for (int j = 0; j < 3; j++)
                        d[j] = ct * L->e[j] + st * m[j];
                    integrand(L, d, val);
                    double w = wl * wt[q] * st * st;
                    s0 += w * val[0];
                    s1 += w * val[1];
                }
            }
        }
    }
    double norm = 2.0 / (M_PI * (1.0 + L->vs[2]));
    out[0] = s0 * norm;
    out[1] = s1 * norm;
}

/* Set up L for one lobe of i (front): the stretch, the lune frame and the validity forms
 * (reflection: 2(i·H)H_z − i_z|H|² > 0 for H = S·d, i.e. o_z > 0; refraction with η' > 1
 * always valid; with η' < 1, k = 1 − η'²: no total internal reflection (i·H)² − k|H|² > 0,
 * and o_z < 0 ⇔ ℓ·H < 0 or i_z²((i·H)² − k|H|²) − (ℓ·H)² > 0 with ℓ = k z − i_z i). */
static void lobe_init(lobe_ctx *L, acc_kind kind, const double i[3], double ax, double ay,
                      double eta)
{
    memset(L, 0, sizeof *L);
    L->kind = kind;
    v3_set(L->i, i[0], i[1], i[2]);
    v3_set(L->s, ax, ay, 1.0);
    L->eta = eta;
    vndf_stretch(i, ax, ay, L->vs);
    double rho = hypot(L->vs[0], L->vs[1]);
    if (rho > 1e-300)
        v3_set(L->p, L->vs[0] / rho, L->vs[1] / rho, 0.0);
    else
        v3_set(L->p, 1.0, 0.0, 0.0);
    v3_set(L->e, -L->p[1], L->p[0], 0.0); /* z × p */
    L->lv = atan2(L->vs[2], rho);
    L->lmax = L->lv + 0.5 * M_PI;
    double z[3] = { 0.0, 0.0, 1.0 };
    if (kind != ACC_WALTER) {
        L->nq = 1;
        qf_add(&L->q[0], L->s, i, z, 1, 1.0);
        qf_add_identity(&L->q[0], L->s, -i[2]);
    } else if (eta < 1.0) {
        double k = 1.0 - eta * eta, l[3];
        L->tir = 1;
        qf_add(&L->q[0], L->s, i, i, 0, 1.0);
        qf_add_identity(&L->q[0], L->s, -k);
        for (int j = 0; j < 3; j++)
            l[j] = k * z[j] - i[2] * i[j];
        qf_add(&L->q[1], L->s, i, i, 0, i[2] * i[2]);
        qf_add_identity(&L->q[1], L->s, -i[2] * i[2] * k);
        qf_add(&L->q[1], L->s, l, l, 0, -1.0);
        for (int j = 0; j < 3; j++)
            L->lin[j] = L->s[j] * l[j];
    }
}

int gn_walter_albedo_basis(const gn_walter_nl *nl, const double i[3], int n,
                           double R[GN_WALTER_NCOL], double T[GN_WALTER_NCOL])
{
    for (int k = 0; k < GN_WALTER_NCOL; k++)
        R[k] = T[k] = 0.0;
    if (gn_walter_nl_check(nl, NULL) || nl->tlobe == GN_TLOBE_CAL)
        return GN_EINVAL;
    if (n <= 0)
        n = 64;
    if (n > ALBEDO_NMAX)
        return GN_ERANGE;
    if (!(i[2] != 0.0))
        return 0; /* in the plane: every column is 0 */
    double *gx = malloc(6 * sizeof(double) * (size_t)n);
    if (!gx)
        return GN_ENOMEM;
    double *gw = gx + n, *work = gw + n;
    gauss_legendre(n, gx, gw);

    int back = i[2] < 0.0;
    double fi[3];
    if (back)
        v3_mirror(fi, i);
    else
        v3_set(fi, i[0], i[1], i[2]);
    double acc[2];
    lobe_ctx L;
    R[GN_COL_KD] = 1.0;
    T[GN_COL_KDT] = 1.0;
    lobe_init(&L, ACC_REFL, fi, nl->alpha_rx, nl->alpha_ry, 0.0);
    vndf_quadrature(&L, n, gx, gw, work, acc);
    R[GN_COL_RA] = acc[0];
    R[GN_COL_RB] = acc[1];
    if (nl->tlobe == GN_TLOBE_WALTER || nl->tlobe == GN_TLOBE_THIN) {
        if (nl->tlobe == GN_TLOBE_WALTER)
            lobe_init(&L, ACC_WALTER, fi, nl->alpha_t, nl->alpha_t,
                      back ? 1.0 / nl->eta : nl->eta);
        else
            lobe_init(&L, ACC_THIN, fi, nl->alpha_t, nl->alpha_t, 0.0);
        vndf_quadrature(&L, n, gx, gw, work, acc);
        T[GN_COL_T] = acc[0];
    }
    free(gx);
    return 0;
}

int gn_walter_albedo(const gn_walter *m, const double i[3], int n, double *R, double *T)
{
    double r[GN_WALTER_NCOL], t[GN_WALTER_NCOL];
    int rc = gn_walter_albedo_basis(&m->nl, i, n, r, t);
    *R = gn_walter_dot(m->c, r);
    *T = gn_walter_dot(m->c, t);
    return rc;
}
