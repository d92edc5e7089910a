/* lobes.c — the DSF of one incident direction and part as a sum of Gaussian lobes:
 * placement by an adaptive quadtree over an equal-solid-angle Shirley–Chiu grid of the
 * hemisphere (one lobe per leaf at the leaf centre, σ proportional to the leaf's angular
 * size), then the amplitudes refined by non-negative least squares against the samples in
 * BSDF space with their solid-angle weights (RADIANCE keeps the one-shot placement
 * amplitudes, which flattens peaks by ≈ 40 %, notes/interp.md §3.1). Leaves without
 * samples inside the measured range (the detector's shadow around the incident
 * direction) get a lobe too: the least squares fills the hole from its shoulders.
 * Transmission also gets its support (fit_support: where the data end, a microfacet BTDF's
 * cone), samples beyond it leave the fit, the rest are weighted toward relative error
 * (rel_weight) and the masses scaled to the data's albedo. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

_Static_assert(sizeof(ip_lobe) == 5 * sizeof(double), "ip_lobe: five doubles (lbucket stride)");

#define LMAX 7       /* finest grid 128² (cells ≈ (1.1°)²) */
#define LMIN 3       /* coarsest leaves 8² (≈ 18°) */
#define KAPPA 0.7    /* σ = KAPPA × leaf angular size */
#define TOL 0.15     /* subdivide while the children's means spread more than this … */
#define FLOOR_R 0.01 /* … relative to the mean + this fraction of the peak (reflection) */
#define FLOOR_T 0.2  /* (transmission) */
#define PEAK_CELLS 2 /* finest cells: the half-maximum radius over this (peak_level) */

/* Equal-solid-angle disk point of a direction (|z| used: both hemispheres map to the
 * unit disk), then the concentric map to [0,1)². */
static void dir_to_sq(const double v[3], double sq[2])
{
    double s = 1.0 / sqrt(1.0 + fabs(v[2]));
    double x = v[0] * s, y = v[1] * s, a, b;
    double r = sqrt(x * x + y * y);
    if (r == 0) {
        sq[0] = sq[1] = 0.5;
        return;
    }
    if (fabs(x) >= fabs(y)) {
        a = x >= 0 ? r : -r;
        b = a * (4 / IP_PI) * atan(y / x);
    } else {
        b = y >= 0 ? r : -r;
        a = b * (4 / IP_PI) * atan(x / y);
    }
    sq[0] = 0.5 * (a + 1);
    sq[1] = 0.5 * (b + 1);
}

static void sq_to_dir(double u, double v, int sgn, double d[3])
{
    double a = 2 * u - 1, b = 2 * v - 1, r, ph;
    if (a == 0 && b == 0) {
        d[0] = d[1] = 0;
        d[2] = sgn;
        return;
    }
    if (fabs(a) > fabs(b)) {
        r = a;
        ph = (IP_PI / 4) * (b / a);
    } else {
        r = b;
        ph = IP_PI / 2 - (IP_PI / 4) * (a / b);
    }
    double x = r * cos(ph), y = r * sin(ph), r2 = x * x + y * y;
    if (r2 > 1)
        r2 = 1;
    double s = sqrt(2 - r2);
    d[0] = x * s;
    d[1] = y * s;
    d[2] = sgn * (1 - r2);
    gn_ip_norm(d);
}

typedef struct pyr {
    double *sw[LMAX + 1], *swd[LMAX + 1];
    int *cnt[LMAX + 1];
} pyr;

typedef struct leafs {
    ip_lobe *l;
    size_t n, cap;
} leafs;

typedef struct qctx {
    pyr *p;
    leafs *out;
    int sgn;
    double floor, tol, zmin; /* cos of the most grazing sampled θo */
    int lmax;                /* finest level for this DSF (peak_level) */
    int err;
} qctx;

static void add_leaf(qctx *q, int l, int x, int y)
{
    int N = 1 << l;
    double d[3];
    sq_to_dir((x + 0.5) / N, (y + 0.5) / N, q->sgn, d);
    if (q->p->cnt[l][y * N + x] == 0 && fabs(d[2]) < q->zmin)
        return; /* beyond the measured range: no lobe */
    if (q->out->n == q->out->cap) {
        size_t nc = q->out->cap ? 2 * q->out->cap : 256;
        ip_lobe *nl = realloc(q->out->l, nc * sizeof *nl);
        if (!nl) {
            q->err = GN_ENOMEM;
            return;
        }
        q->out->l = nl;
        q->out->cap = nc;
    }
    ip_lobe *lb = &q->out->l[q->out->n++];
    memcpy(lb->c, d, sizeof d);
    lb->sig = KAPPA * sqrt(2 * IP_PI) / N;
    lb->m = 0;
}

/* The finest level the peak needs: cells no smaller than a quarter of the radius of the
 * region above half the highest cell mean (its area counted on the finest grid), so a
 * broad peak is not tiled with needlessly many tiny lobes (they cost the transport plans
 * quadratically) while a narrow one still reaches LMAX. */
static int peak_level(const pyr *p, double dmax)
{
    int N = 1 << LMAX, cnt = 0;
    for (int k = 0; k < N * N; k++)
        if (p->cnt[LMAX][k] && p->swd[LMAX][k] / p->sw[LMAX][k] >= 0.5 * dmax)
            cnt++;
    double r = sqrt(cnt * (2 * IP_PI / (N * (double)N)) / IP_PI), h = r / PEAK_CELLS;
    int l = h > 0 ? (int)ceil(log2(sqrt(2 * IP_PI) / h)) : LMAX;
    return l < LMIN + 1 ? LMIN + 1 : l > LMAX ? LMAX : l;
}

/* Spread (max − min) of the four children's mean BSDF, empty children left out. */
static double minmax(const qctx *q, int l, int x, int y)
{
    double lo = INFINITY, hi = -INFINITY;
    int M = 2 << l;
    for (int k = 0; k < 4; k++) {
        int cx = 2 * x + (k & 1), cy = 2 * y + (k >> 1);
        if (q->p->cnt[l + 1][cy * M + cx] == 0)
            continue;
        double m = q->p->swd[l + 1][cy * M + cx] / q->p->sw[l + 1][cy * M + cx];
        lo = m < lo ? m : lo;
        hi = m > hi ? m : hi;
    }
    return hi - lo;
}

/* Subdivide while the children's mean BSDFs spread more than tol relative to the node's
 * mean (+ floor), down to LMAX; always to LMIN. */
static void quad(qctx *q, int l, int x, int y)
{
    int N = 1 << l;
    int c = q->p->cnt[l][y * N + x];
    if (l >= q->lmax || (l >= LMIN && c < 8)) {
        add_leaf(q, l, x, y);
        return;
    }
    if (l >= LMIN) {
        double mean = q->p->swd[l][y * N + x] / q->p->sw[l][y * N + x];
        if (!(minmax(q, l, x, y) > q->tol * (fabs(mean) + q->floor))) {
            add_leaf(q, l, x, y);
            return;
        }
    }
    for (int k = 0; k < 4; k++)
        quad(q, l + 1, 2 * x + (k & 1), 2 * y + (k >> 1));
}

/* Non-negative least squares on the normal equations G x = b: projected Gauss–Seidel, then
 * exact solves on the support (Cholesky) accepted when they stay non-negative. */

/* Σ_k a[k]·b[k], k < n, with four partial sums (the compiler may not reassociate). */
static double dotn(const double *a, const double *b, size_t n)
{
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    size_t k = 0;
    for (; k + 4 <= n; k += 4) {
        s0 += a[k] * b[k];
        s1 += a[k + 1] * b[k + 1];
        s2 += a[k + 2] * b[k + 2];
        s3 += a[k + 3] * b[k + 3];
    }
    for (; k < n; k++)
        s0 += a[k] * b[k];
    return (s0 + s1) + (s2 + s3);
}

/* Solve A x = b in place (x holds b) by Cholesky, A symmetric positive definite (row-major,
 * overwritten by its factor). Only A's envelope is worked: row i's entries before its first
 * nonzero f[i] stay zero in the factor too, so every dot product starts at the later of the
 * two rows' first nonzeros (the lobes come finest first, so the broad lobes that overlap
 * everything are the last rows and the envelope is narrow). f is scratch (n). −1 when A is
 * not positive definite. */
static int cholesky_solve(double *A, double *x, size_t n, size_t *f)
{
    for (size_t i = 0; i < n; i++) {
        size_t j = 0;
        while (j < i && A[i * n + j] == 0)
            j++;
        f[i] = j;
    }
    for (size_t j = 0; j < n; j++) {
        const double *rj = A + j * n;
        double s = A[j * n + j] - dotn(rj + f[j], rj + f[j], j - f[j]);
        if (s <= 0)
            return -1;
        s = sqrt(s);
        A[j * n + j] = s;
        for (size_t i = j + 1; i < n; i++) {
            if (f[i] > j)
                continue; /* L[i][j] is 0 */
            size_t k0 = f[i] > f[j] ? f[i] : f[j];
            A[i * n + j] = (A[i * n + j] - dotn(A + i * n + k0, rj + k0, j - k0)) / s;
        }
    }
    for (size_t i = 0; i < n; i++) {
        double t = x[i];
        for (size_t k = f[i]; k < i; k++)
            t -= A[i * n + k] * x[k];
        x[i] = t / A[i * n + i];
    }
    for (size_t i = n; i-- > 0;) {
        double t = x[i];
        for (size_t k = i + 1; k < n; k++)
            if (f[k] <= i)
                t -= A[k * n + i] * x[k];
        x[i] = t / A[i * n + i];
    }
    return 0;
}

/* G's rows compressed (the lobe pairs some sample sees both of): columns cols[off[k] …
 * off[k+1]) ascending with their values vals[…]. G is sparse — most lobe pairs never
 * overlap — so a sweep costs its nonzeros, not n², and reads them in one run. */
typedef struct spat {
    size_t *off;
    int *cols;
    double *vals;
} spat;

static void spat_free(spat *sp)
{
    free(sp->off);
    free(sp->cols);
    free(sp->vals);
}

static int spat_make(const double *G, size_t n, spat *sp)
{
    size_t nz = 0;
    for (size_t k = 0; k < n * n; k++)
        nz += G[k] != 0;
    sp->off = malloc((n + 1) * sizeof *sp->off);
    sp->cols = malloc((nz ? nz : 1) * sizeof *sp->cols);
    sp->vals = malloc((nz ? nz : 1) * sizeof *sp->vals);
    if (!sp->off || !sp->cols || !sp->vals) {
        spat_free(sp);
        return GN_ENOMEM;
    }
    size_t m = 0;
    for (size_t k = 0; k < n; k++) {
        sp->off[k] = m;
        for (size_t j = 0; j < n; j++)
            if (G[k * n + j] != 0) {
                sp->cols[m] = (int)j;
                sp->vals[m++] = G[k * n + j];
            }
    }
    sp->off[n] = m;
    return 0;
}

/* Row k of G times x over its nonzeros, in four partial sums taken in turn. */
static double dot_row(const spat *sp, size_t k, const double *x)
{
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    size_t t = sp->off[k], e = sp->off[k + 1];
    const int *c = sp->cols;
    const double *v = sp->vals;
    for (; t + 4 <= e; t += 4) {
        s0 += v[t] * x[c[t]];
        s1 += v[t + 1] * x[c[t + 1]];
        s2 += v[t + 2] * x[c[t + 2]];
        s3 += v[t + 3] * x[c[t + 3]];
    }
    for (; t < e; t++)
        s0 += v[t] * x[c[t]];
    return (s0 + s1) + (s2 + s3);
}

static void pgs(const double *G, const spat *sp, const double *b, double *x, size_t n, int sweeps)
{
    for (int it = 0; it < sweeps; it++) {
        double change = 0, scale = 0;
        for (size_t k = 0; k < n; k++) {
            double gkk = G[k * n + k];
            if (gkk <= 0) {
                x[k] = 0;
                continue;
            }
            double r = b[k] - dot_row(sp, k, x);
            double nx = x[k] + r / gkk;
            if (nx < 0)
                nx = 0;
            change += fabs(nx - x[k]);
            scale += nx;
            x[k] = nx;
        }
        if (change <= 1e-10 * scale)
            break;
    }
}

/* Non-negative least squares G x = b (G n × n, row-major): projected Gauss–Seidel in
 * index order, then up to four active-set rounds, each an exact solve on the positive
 * variables taken in ord's order (a permutation of 0 … n−1: the Cholesky's envelope is
 * narrow when the variables that couple to most others come last). */
static int nnls(const double *G, const double *b, double *x, size_t n, const size_t *ord)
{
    spat sp;
    if (spat_make(G, n, &sp))
        return GN_ENOMEM;
    pgs(G, &sp, b, x, n, 40);
    size_t *P = malloc(2 * n * sizeof *P);
    double *A = NULL, *y = NULL;
    size_t np = 0;
    if (!P) {
        spat_free(&sp);
        return GN_ENOMEM;
    }
    for (int round = 0; round < 4; round++) {
        np = 0;
        for (size_t t = 0; t < n; t++)
            if (x[ord[t]] > 0)
                P[np++] = ord[t];
        if (np == 0)
            break;
        free(A);
        free(y);
        A = malloc(np * np * sizeof *A);
        y = malloc(np * sizeof *y);
        if (!A || !y)
            break;
        for (size_t i = 0; i < np; i++) {
            for (size_t j = 0; j < np; j++)
                A[i * np + j] = G[P[i] * n + P[j]];
            y[i] = b[P[i]];
        }
        if (cholesky_solve(A, y, np, P + n))
            break;
        int neg = 0;
        for (size_t i = 0; i < np; i++)
            if (y[i] < 0)
                neg = 1;
        if (!neg) {
            for (size_t i = 0; i < np; i++)
                x[P[i]] = y[i];
            /* zero variables whose gradient says they should enter */
            int enter = 0;
            for (size_t k = 0; k < n && !enter; k++)
                if (x[k] == 0 && G[k * n + k] > 0) {
                    double r = b[k] - dot_row(&sp, k, x);
                    if (r > 1e-9 * (fabs(b[k]) + 1e-300))
                        enter = 1;
                }
            if (!enter)
                break;
            pgs(G, &sp, b, x, n, 40);
        } else {
            /* step from x towards y until the first support variable reaches 0 */
            double step = 1;
            for (size_t i = 0; i < np; i++)
                if (y[i] < 0) {
                    double s = x[P[i]] / (x[P[i]] - y[i]);
                    if (s < step)
                        step = s;
                }
            for (size_t i = 0; i < np; i++) {
                double v = x[P[i]] + step * (y[i] - x[P[i]]);
                x[P[i]] = v > 0 ? v : 0;
            }
            pgs(G, &sp, b, x, n, 40);
        }
    }
    free(A);
    free(y);
    free(P);
    spat_free(&sp);
    return 0;
}

/* The (lobe, exp value) pairs of every sample within reach of a lobe: sample s owns
 * [off[s], off[s+1]). */
typedef struct ecache {
    size_t *off;
    int *k;
    double *e;
    size_t n, cap;
} ecache;

/* Room for the pairs of every sample at once (an upper bound, taken once): 0 or
 * GN_ENOMEM. */
static int ec_reserve(ecache *c, size_t most)
{
    c->cap = most ? most : 1;
    c->k = malloc(c->cap * sizeof *c->k);
    c->e = malloc(c->cap * sizeof *c->e);
    return c->k && c->e ? 0 : GN_ENOMEM;
}

static void ec_free(ecache *c)
{
    free(c->off);
    free(c->k);
    free(c->e);
}

/* The support of a transmission DSF from its samples (ip_sup): centre the highest sample
 * (then the weighted mean direction of the samples within 10° of it above half of it);
 * samples binned by azimuth about it (IP_NSUP bins) and angle from it (SUP_RING rings);
 * in each azimuth bin the radius is that of the outermost ring whose mean BSDF is
 * significant — above SUP_NSIG × the noise σ/√count, σ the RMS of the negative samples
 * (additive noise is symmetric about the true zero), and above 1e-9 of the peak — taken at
 * its outermost sample above SUP_NSIG × σ (its outer edge when it has none), or π when that
 * ring is the outermost one sampled (the data end before the DSF does).
 * s->on 0 when there is no positive sample or no memory. */
#define SUP_RING (1.0 * IP_DEG)
#define SUP_NR 180
#define SUP_NSIG 5.0
static void fit_support(const ip_fit_in *in, ip_sup *sup)
{
    memset(sup, 0, sizeof *sup);
    size_t best = in->n;
    double sneg = 0;
    size_t nneg = 0;
    for (size_t s = 0; s < in->n; s++) {
        if (!isfinite(in->y[s]))
            continue;
        if (best == in->n || in->y[s] > in->y[best])
            best = s;
        if (in->y[s] < 0)
            sneg += in->y[s] * in->y[s], nneg++;
    }
    if (best == in->n || !(in->y[best] > 0))
        return;
    double ymax = in->y[best], c[3] = {0, 0, 0}, cmin = cos(10 * IP_DEG);
    for (size_t s = 0; s < in->n; s++)
        if (isfinite(in->y[s]) && in->y[s] >= 0.5 * ymax &&
            gn_ip_dot(in->o[s], in->o[best]) >= cmin)
            for (int k = 0; k < 3; k++)
                c[k] += in->w[s] * in->o[s][k];
    if (!(gn_ip_dot(c, c) > 0))
        return;
    gn_ip_norm(c);
    double *sum = calloc((size_t)IP_NSUP * SUP_NR, sizeof *sum);
    int *cnt = calloc((size_t)IP_NSUP * SUP_NR, sizeof *cnt);
    double *rmx = calloc((size_t)IP_NSUP * SUP_NR, sizeof *rmx);
    if (!sum || !cnt || !rmx) {
        free(sum);
        free(cnt);
        free(rmx);
        return;
    }
    double e1[3], e2[3], sig = nneg ? sqrt(sneg / (double)nneg) : 0;
    gn_ip_sup_frame(c, e1, e2);
    for (size_t s = 0; s < in->n; s++) {
        if (!isfinite(in->y[s]))
            continue;
        double psi, rho;
        gn_ip_sup_polar(c, e1, e2, in->o[s], &psi, &rho);
        int a = (int)((psi + IP_PI) / (2 * IP_PI) * IP_NSUP), b = (int)(rho / SUP_RING);
        a = a < 0 ? 0 : a >= IP_NSUP ? IP_NSUP - 1 : a;
        b = b < 0 ? 0 : b >= SUP_NR ? SUP_NR - 1 : b;
        size_t k = (size_t)a * SUP_NR + (size_t)b;
        sum[k] += in->y[s];
        cnt[k]++;
        /* the outermost sample above the noise in each cell: the radius stops there, not
         * at its ring's outer edge (walter-iso T truth log RMS 0.305 → 0.278: fewer true
         * zeros inside the support) */
        if (in->y[s] > SUP_NSIG * sig && rho > rmx[k])
            rmx[k] = rho;
    }
    for (int a = 0; a < IP_NSUP; a++) {
        int outer = -1, edge = -1;
        for (int b = SUP_NR - 1; b >= 0 && edge < 0; b--) {
            int n = cnt[a * SUP_NR + b];
            if (!n)
                continue;
            if (outer < 0)
                outer = b;
            double mean = sum[a * SUP_NR + b] / n;
            if (mean > SUP_NSIG * sig / sqrt((double)n) && mean > 1e-9 * ymax)
                edge = b;
        }
        sup->r[a] = (float)(outer >= 0 && edge == outer ? IP_PI : (edge + 1) * SUP_RING);
        if (edge >= 0 && edge != outer && rmx[a * SUP_NR + edge] > edge * SUP_RING)
            sup->r[a] = (float)rmx[a * SUP_NR + edge];
    }
    free(sum);
    free(cnt);
    free(rmx);
    memcpy(sup->c, c, sizeof c);
    sup->on = 1;
}

/* The least-squares weight of sample s beside its solid angle. Reflection 1. Transmission
 * (|y| + REL_EPS)^−REL_P: between absolute and relative error, so the tails a few decades
 * under the peak are fitted too (they decide the log error; plain least squares in BSDF
 * leaves them to broad lobes sized by the peak's residuals), REL_EPS the log error's own
 * floor (post/heldout.c). walter-iso T truth log RMS with the support, REL_P 0 / 0.5 /
 * 0.75 / 1: 0.45 / 0.33 / 0.30 / 0.29; 1 leaves the unmeasured incidences' T albedo 4 %
 * light (the transport smears the tail-heavy lobe sets), 0.75 within 0.6 %; 2 loses the
 * peak (rel RMS 0.97). */
#define REL_EPS 1e-3
#define REL_P 0.75
static double rel_weight(const ip_fit_in *in, size_t s)
{
    return in->sgn > 0 ? 1 : pow(fabs(in->y[s]) + REL_EPS, -REL_P);
}

/* The support's mask at o (gn_ip_qset_mask's rule for one DSF). */
static double sup_mask(const ip_sup *sp, const double e1[3], const double e2[3], const double o[3])
{
    if (!sp->on)
        return 1;
    double psi, rho;
    gn_ip_sup_polar(sp->c, e1, e2, o, &psi, &rho);
    double r = gn_ip_sup_radius(sp->r, psi);
    return rho <= r ? 1 : rho >= r + IP_SUP_RAMP ? 0 : 1 - (rho - r) / IP_SUP_RAMP;
}

/* Whether sample s is a zero just inside the support's edge: within SUP_EDGE of the
 * radius and below EDGE_ZERO. Where the BTDF stops at a cone (the Walter BTDF at θi 75°:
 * 0.8 sr⁻¹ at an exit of 80°, 0 past 80.6°) the support's radius, one per 11° azimuth bin,
 * lies beyond the edge at some azimuths of its bin, so zeros lie inside it; with the tail
 * weights (178 at zero against 1.2 at 0.8, rel_weight) they outweighed the signal beside
 * them and the lobes that carry the last measured values were set to 0 (the demo
 * capture's θi 75° tail at exit 70–80°: 0.05–0.16 against the model's 0.78–0.86; now
 * 0.58–1.05). Those samples leave the least squares, so the lobes follow the signal inside
 * and the error stays between the true edge and the radius. Measured (walter-iso T truth
 * log RMS; test_interp_tedge's tail as a fraction of the model): band 1°, threshold 1e-4:
 * 0.278, 0.56; band 3°, 1e-4: 0.279, 0.82; band 3°, 1e-3: 0.287. The threshold sits at
 * the Mountain sets' noise (σ ≈ 1e-4). */
#define SUP_EDGE (3.0 * IP_DEG)
#define EDGE_ZERO (0.1 * REL_EPS)
static int at_edge_zero(const ip_fit_in *in, size_t s, const ip_sup *sp, const double e1[3],
                        const double e2[3])
{
    if (!sp->on || in->sgn > 0 || !(fabs(in->y[s]) < EDGE_ZERO))
        return 0;
    double psi, rho;
    gn_ip_sup_polar(sp->c, e1, e2, in->o[s], &psi, &rho);
    return rho > gn_ip_sup_radius(sp->r, psi) - SUP_EDGE;
}

/* The lobe indices by σ ascending, index order among equals (malloc'd; NULL when out of
 * memory). */
typedef struct skey {
    double sig;
    size_t k;
} skey;

static int cmp_skey(const void *a, const void *b)
{
    const skey *x = a, *y = b;
    if (x->sig != y->sig)
        return x->sig < y->sig ? -1 : 1;
    return (x->k > y->k) - (x->k < y->k);
}

static size_t *fine_first(const ip_lobe *l, size_t n)
{
    skey *t = malloc((n ? n : 1) * sizeof *t);
    size_t *ord = malloc((n ? n : 1) * sizeof *ord);
    if (!t || !ord) {
        free(t);
        free(ord);
        return NULL;
    }
    for (size_t k = 0; k < n; k++)
        t[k] = (skey){l[k].sig, k};
    qsort(t, n, sizeof *t, cmp_skey);
    for (size_t k = 0; k < n; k++)
        ord[k] = t[k].k;
    free(t);
    return ord;
}

int gn_ip_fit_dsf(const ip_fit_in *in, ip_fit_out *out)
{
    memset(out, 0, sizeof *out);
    pyr p = {{0}, {0}, {0}};
    leafs lv = {0};
    int rc = 0;
    double *G = NULL, *b = NULL, *x = NULL, *gv = NULL, *smk = NULL;
    int *gi = NULL, *sbin = NULL;
    for (int l = 0; l <= LMAX; l++) {
        size_t N = (size_t)1 << l;
        p.sw[l] = calloc(N * N, sizeof(double));
        p.swd[l] = calloc(N * N, sizeof(double));
        p.cnt[l] = calloc(N * N, sizeof(int));
        if (!p.sw[l] || !p.swd[l] || !p.cnt[l]) {
            rc = GN_ENOMEM;
            goto out;
        }
    }
    double zmin = 1, dmax = 0;
    {
        int N = 1 << LMAX;
        for (size_t s = 0; s < in->n; s++) {
            double sq[2];
            dir_to_sq(in->o[s], sq);
            int x = (int)(sq[0] * N), y = (int)(sq[1] * N);
            x = x < 0 ? 0 : x >= N ? N - 1 : x;
            y = y < 0 ? 0 : y >= N ? N - 1 : y;
            double d = in->y[s]; /* the criterion works on BSDF: a diffuse part is flat */
            p.cnt[LMAX][y * N + x]++;
            p.sw[LMAX][y * N + x] += in->w[s];
            p.swd[LMAX][y * N + x] += in->w[s] * d;
            double z = fabs(in->o[s][2]);
            if (z < zmin)
                zmin = z;
        }
        for (int l = LMAX - 1; l >= 0; l--) {
            int M = 1 << l;
            for (int y = 0; y < M; y++)
                for (int x = 0; x < M; x++)
                    for (int k = 0; k < 4; k++) {
                        int cx = 2 * x + (k & 1), cy = 2 * y + (k >> 1);
                        p.cnt[l][y * M + x] += p.cnt[l + 1][cy * 2 * M + cx];
                        p.sw[l][y * M + x] += p.sw[l + 1][cy * 2 * M + cx];
                        p.swd[l][y * M + x] += p.swd[l + 1][cy * 2 * M + cx];
                    }
        }
        for (int k = 0; k < N * N; k++)
            if (p.cnt[LMAX][k] && p.swd[LMAX][k] / p.sw[LMAX][k] > dmax)
                dmax = p.swd[LMAX][k] / p.sw[LMAX][k];
    }
    if (in->n == 0)
        goto out;
    /* the floor below which variation is not refined: 1 % of the peak for reflection (its
     * diffuse part matters), 20 % for transmission (its tails are noise-level) */
    double floor = (in->sgn > 0 ? FLOOR_R : FLOOR_T) * dmax + 1e-12;
    qctx q = {&p, &lv, in->sgn, floor, TOL, zmin - 0.02, peak_level(&p, dmax), 0};
    quad(&q, 0, 0, 0);
    if (q.err) {
        rc = q.err;
        goto out;
    }
    size_t nl = lv.n;
    if (nl == 0)
        goto out;
    G = calloc(nl * nl, sizeof *G);
    b = calloc(nl, sizeof *b);
    x = calloc(nl, sizeof *x);
    gv = malloc(nl * sizeof *gv);
    gi = malloc(nl * sizeof *gi);
    double *cut = malloc(nl * sizeof *cut);
    if (!G || !b || !x || !gv || !gi || !cut) {
        free(cut);
        rc = GN_ENOMEM;
        goto out;
    }
    ip_lbuck lb;
    for (size_t k = 0; k < nl; k++) {
        double r = 4.5 * lv.l[k].sig; /* e^{-10}: below the data's noise */
        cut[k] = r >= IP_PI ? -2 : cos(r);
        gv[k] = r; /* the radii for the index, before gv is used */
    }
    /* every lobe binned (no wide list), so a bin's lobes come in increasing order */
    if (gn_ip_lbuck_build(&lb, lv.l[0].c, sizeof *lv.l / sizeof(double), gv, nl, INFINITY)) {
        free(cut);
        rc = GN_ENOMEM;
        goto out;
    }
    /* each sample's lobe values exp((d − 1)/σ²), kept for the residual below (the same
     * products in the same order as recomputing them: bitwise, half the exp calls) */
    ecache ec = {NULL, NULL, NULL, 0, 0};
    ec.off = malloc((in->n + 1) * sizeof *ec.off);
    if (!ec.off) {
        gn_ip_lbuck_free(&lb);
        free(cut);
        rc = GN_ENOMEM;
        goto out;
    }
    ip_sup sup;
    double se1[3] = {1, 0, 0}, se2[3] = {0, 1, 0};
    memset(&sup, 0, sizeof sup);
    if (in->sgn < 0) {
        fit_support(in, &sup);
        if (sup.on)
            gn_ip_sup_frame(sup.c, se1, se2);
    }
    /* each sample's mask and bin first: the pairs are at most the bins' lobe counts, so
     * the cache is sized once (pages it never touches cost nothing) */
    smk = malloc((in->n ? in->n : 1) * sizeof *smk);
    sbin = malloc((in->n ? in->n : 1) * sizeof *sbin);
    size_t most = 0;
    if (smk && sbin)
        for (size_t s = 0; s < in->n; s++) {
            smk[s] = sup_mask(&sup, se1, se2, in->o[s]);
            sbin[s] = smk[s] == 0                           ? -1
                      : at_edge_zero(in, s, &sup, se1, se2) ? -2
                                                            : gn_ip_lbuck_bin(in->o[s]);
            if (sbin[s] >= 0)
                most += (size_t)(lb.off[sbin[s] + 1] - lb.off[sbin[s]]);
        }
    if (!smk || !sbin || ec_reserve(&ec, most)) {
        ec_free(&ec);
        gn_ip_lbuck_free(&lb);
        free(cut);
        rc = GN_ENOMEM;
        goto out;
    }
    for (size_t s = 0; s < in->n; s++) {
        const double *o = in->o[s];
        double mk = smk[s];
        out->ssy += in->w[s] * in->y[s] * in->y[s];
        ec.off[s] = ec.n; /* a masked sample owns no pairs */
        if (sbin[s] < 0)
            continue; /* the model is 0 there whatever the lobes do, or the mask's edge */
        double ic = mk / fabs(o[2]), sw = sqrt(in->w[s] * rel_weight(in, s));
        int m = 0, bin = sbin[s];
        for (int j = lb.off[bin]; j < lb.off[bin + 1]; j++) {
            size_t k = (size_t)lb.ids[j];
            double d = gn_ip_dot(lv.l[k].c, o);
            if (d < cut[k])
                continue;
            double sg = lv.l[k].sig, ev = exp((d - 1) / (sg * sg));
            ec.k[ec.n] = (int)k;
            ec.e[ec.n++] = ev;
            gv[m] = sw * ic * ev;
            gi[m++] = (int)k;
        }
        double yy = sw * in->y[s];
        for (int a = 0; a < m; a++) { /* upper triangle (gi increasing) */
            b[gi[a]] += gv[a] * yy;
            double *row = G + (size_t)gi[a] * nl, ga = gv[a];
            for (int c = a; c < m; c++)
                row[gi[c]] += ga * gv[c];
        }
    }
    for (size_t k = 0; k < nl; k++)
        for (size_t j = 0; j < k; j++)
            G[k * nl + j] = G[j * nl + k];
    double tr = 0;
    for (size_t k = 0; k < nl; k++)
        tr += G[k * nl + k];
    for (size_t k = 0; k < nl; k++)
        G[k * nl + k] += 1e-9 * tr / (double)nl;
    ec.off[in->n] = ec.n;
    /* the exact solves' order: finest lobes first, the broad ones that overlap most
     * others last (cholesky_solve's envelope) */
    size_t *ord = fine_first(lv.l, nl);
    if (!ord) {
        ec_free(&ec);
        gn_ip_lbuck_free(&lb);
        free(cut);
        rc = GN_ENOMEM;
        goto out;
    }
    rc = nnls(G, b, x, nl, ord);
    free(ord);
    if (rc) {
        ec_free(&ec);
        gn_ip_lbuck_free(&lb);
        free(cut);
        goto out;
    }
    /* residual on the samples (the lobes within reach, in bin order, from the cache); for
     * transmission the masses are then scaled so the model's albedo on the samples'
     * quadrature (Σ w·f·|cos θo|) is the data's: the weighted least squares above trades
     * the peak's absolute error for the tails' relative one and leaves the peak ≈ 1–2 %
     * light (walter-iso T albedo at 75°: −2.2 % without, see rel_weight) */
    double sff = 0, sfy = 0, am = 0, ad = 0;
    for (size_t s = 0; s < in->n; s++) {
        const double *o = in->o[s];
        double f = 0;
        for (size_t t = ec.off[s]; t < ec.off[s + 1]; t++) {
            size_t k = (size_t)ec.k[t];
            if (x[k] <= 0)
                continue;
            f += x[k] * ec.e[t];
        }
        f *= smk[s] / fabs(o[2]);
        sff += in->w[s] * f * f;
        sfy += in->w[s] * f * in->y[s];
        am += in->w[s] * f * fabs(o[2]);
        ad += in->w[s] * in->y[s] * fabs(o[2]);
    }
    ec_free(&ec);
    double ks = 1;
    if (in->sgn < 0 && am > 0 && ad > 0) {
        ks = ad / am;
        ks = ks < 0.8 ? 0.8 : ks > 1.25 ? 1.25 : ks;
    }
    for (size_t k = 0; k < nl; k++)
        x[k] *= ks;
    out->sse = fmax(0, ks * ks * sff - 2 * ks * sfy + out->ssy);
    gn_ip_lbuck_free(&lb);
    free(cut);
    {
        size_t n = 0;
        double vt = 0;
        for (size_t k = 0; k < nl; k++) {
            if (!(x[k] > 0))
                continue;
            ip_lobe L = lv.l[k];
            double s2 = L.sig * L.sig;
            L.m = x[k] * 2 * IP_PI * s2 * (1 - exp(-2 / s2));
            lv.l[n++] = L;
            vt += L.m;
        }
        out->dsf.l = lv.l;
        out->dsf.sup = sup;
        out->dsf.n = n;
        out->dsf.vtot = vt;
        lv.l = NULL;
    }
out:
    for (int l = 0; l <= LMAX; l++) {
        free(p.sw[l]);
        free(p.swd[l]);
        free(p.cnt[l]);
    }
    free(lv.l);
    free(G);
    free(b);
    free(x);
    free(gv);
    free(gi);
    free(smk);
    free(sbin);
    return rc;
}
