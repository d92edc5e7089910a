/* test_emd_cert.c — the exact transport of interp/plan.c (gn_ip_emd, gn_ip_plan_dsf) against
 * an independent optimality certificate. For a plan f the test builds the residual graph
 * (row i → column j at cost c_ij always; column j → row i at −c_ij where f_ij > 0) and runs
 * Bellman–Ford from a virtual source: it converges exactly when no negative cycle exists
 * (the plan is optimal), and its distances give dual potentials u_i = −d_i, v_j = d_j with
 * u_i + v_j ≤ c_ij + ε everywhere and equality within ε on the plan's cells. The dual value
 * Σ sa·u + Σ sb·v is then a lower bound on every plan's cost (up to ε), so the plan's cost
 * must equal it to ~1e-12 relative. Also: marginals equal the masses, at most na + nb − 1
 * entries, and cases with a known optimum (one row, one column, identical sets). */
#include "check.h"
#include "internal.h"

#include <stdint.h>

static uint64_t rs = 0x2545F4914F6CDD1Dull;
static double u01(void)
{
    rs = rs * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(rs >> 11) * 0x1.0p-53;
}

/* Bellman–Ford on the residual graph of plan e (n entries); returns the dual value in *dual
 * and 0, or −1 when it does not converge within na + nb + 1 rounds (a negative cycle). */
static int certificate(int na, int nb, const double *sa, const double *sb, const double *c,
                       const ip_pent *e, size_t n, double eps, double *dual)
{
    int V = na + nb;
    double *d = calloc((size_t)V, sizeof *d); /* virtual source: 0 to every node */
    int ok = -1;
    for (int round = 0; round <= V + 1; round++) {
        int changed = 0;
        for (int i = 0; i < na; i++)
            for (int j = 0; j < nb; j++) {
                double x = d[i] + c[i * nb + j];
                if (x < d[na + j] - eps)
                    d[na + j] = x, changed = 1;
            }
        for (size_t k = 0; k < n; k++) {
            double x = d[na + e[k].b] - c[e[k].a * nb + e[k].b];
            if (x < d[e[k].a] - eps)
                d[e[k].a] = x, changed = 1;
        }
        if (!changed) {
            ok = 0;
            break;
        }
    }
    double D = 0;
    for (int i = 0; i < na; i++)
        D -= sa[i] * d[i];
    for (int j = 0; j < nb; j++)
        D += sb[j] * d[na + j];
    *dual = D;
    free(d);
    return ok;
}

/* Marginals, entry count and cost of a plan; then the certificate. name for messages. */
static void check_plan(const char *name, int na, int nb, const double *sa, const double *sb,
                       const double *c, const ip_pent *e, size_t n, double cost)
{
    double *ra = calloc((size_t)na, sizeof *ra), *rb = calloc((size_t)nb, sizeof *rb), cs = 0,
           cmax = 0;
    CHECK_MSG(n <= (size_t)(na + nb - 1), "%s: %zu entries > na + nb - 1", name, n);
    int inrange = 1;
    for (size_t k = 0; k < n; k++) {
        if (!(e[k].a >= 0 && e[k].a < na && e[k].b >= 0 && e[k].b < nb && e[k].m > 0)) {
            inrange = 0;
            continue;
        }
        ra[e[k].a] += e[k].m;
        rb[e[k].b] += e[k].m;
        cs += e[k].m * c[e[k].a * nb + e[k].b];
    }
    CHECK_MSG(inrange, "%s: an entry out of range or not positive", name);
    double wa = 0, wb = 0;
    for (int i = 0; i < na; i++)
        wa = fmax(wa, fabs(ra[i] - sa[i]));
    for (int j = 0; j < nb; j++)
        wb = fmax(wb, fabs(rb[j] - sb[j]));
    CHECK_MSG(wa <= 1e-12 && wb <= 1e-12, "%s: marginals off by %g (rows), %g (columns)", name, wa,
              wb);
    CHECK_NEAR(cs, cost, 1e-12, 1e-15);
    for (int k = 0; k < na * nb; k++)
        cmax = fmax(cmax, c[k]);
    double eps = 1e-14 * (cmax > 0 ? cmax : 1), dual = 0;
    int rc = certificate(na, nb, sa, sb, c, e, n, eps, &dual);
    CHECK_MSG(rc == 0, "%s: a negative cycle in the residual graph (not optimal)", name);
    CHECK_MSG(fabs(cost - dual) <= 1e-12 * fmax(fabs(cost), cmax * 1e-3) + 1e-15,
              "%s: cost %.17g, dual bound %.17g", name, cost, dual);
    free(ra);
    free(rb);
}

static void masses(double *s, int n, double zero_frac, int equal)
{
    double t = 0;
    for (int k = 0; k < n; k++)
        s[k] = equal ? 1 : (u01() < zero_frac ? 0 : 0.01 + u01() * u01() * 5), t += s[k];
    if (t == 0)
        s[0] = t = 1;
    for (int k = 0; k < n; k++)
        s[k] /= t;
}

/* Unit vector at polar angle th, azimuth ph. */
static void dir(double th, double ph, double o[3])
{
    o[0] = sin(th) * cos(ph);
    o[1] = sin(th) * sin(ph);
    o[2] = cos(th);
}

static double sqangle(const double a[3], const double b[3])
{
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    d = d > 1 ? 1 : d < -1 ? -1 : d;
    double g = acos(d);
    return g * g;
}

/* Solve and check one problem. */
static void run(const char *name, int na, int nb, const double *sa, const double *sb,
                const double *c, const double *ka, const double *kb)
{
    ip_pent *e = NULL;
    size_t n = 0;
    double cost = -1;
    int rc = gn_ip_emd_keyed(sa, (size_t)na, sb, (size_t)nb, c, ka, kb, &e, &n, &cost);
    CHECK_MSG(rc == 0, "%s: rc %d", name, rc);
    if (!rc)
        check_plan(name, na, nb, sa, sb, c, e, n, cost);
    free(e);
}

int main(void)
{
    enum { MAXN = 260 };
    static double c[MAXN * MAXN];
    double sa[MAXN], sb[MAXN], ka[MAXN], kb[MAXN];
    double pa[MAXN][3], pb[MAXN][3];
    char name[96];

    /* lobe-like geometry: points in a 25° cap, the second set shifted by 8° along x (mass
     * moves past the solver's nearest-column set), skewed masses; keys along the shift */
    for (int rep = 0; rep < 6; rep++) {
        int na = 150 + 20 * rep, nb = 260 - 15 * rep;
        for (int i = 0; i < na; i++) {
            dir(25 * IP_DEG * sqrt(u01()), 2 * IP_PI * u01(), pa[i]);
            ka[i] = pa[i][0];
        }
        for (int j = 0; j < nb; j++) {
            double q[3];
            dir(25 * IP_DEG * sqrt(u01()), 2 * IP_PI * u01(), q);
            double s = sin(8 * IP_DEG), co = cos(8 * IP_DEG); /* rotate about y */
            pb[j][0] = co * q[0] + s * q[2];
            pb[j][1] = q[1];
            pb[j][2] = -s * q[0] + co * q[2];
            kb[j] = pb[j][0];
        }
        masses(sa, na, rep == 2 ? 0.3 : 0, 0);
        masses(sb, nb, rep == 4 ? 0.3 : 0, 0);
        for (int i = 0; i < na; i++)
            for (int j = 0; j < nb; j++)
                c[i * nb + j] = sqangle(pa[i], pb[j]);
        snprintf(name, sizeof name, "cap %dx%d rep %d", na, nb, rep);
        run(name, na, nb, sa, sb, c, ka, kb);
        snprintf(name, sizeof name, "cap %dx%d rep %d, index keys", na, nb, rep);
        run(name, na, nb, sa, sb, c, NULL, NULL);
    }

    /* uniform random costs, and integer costs 0…3 (many ties) */
    for (int rep = 0; rep < 4; rep++) {
        int na = 120 + 37 * rep, nb = 200 - 23 * rep;
        masses(sa, na, 0.1, 0);
        masses(sb, nb, 0.1, 0);
        for (int k = 0; k < na * nb; k++)
            c[k] = rep & 1 ? (double)(int)(4 * u01()) : u01();
        snprintf(name, sizeof name, "random %dx%d %s", na, nb, rep & 1 ? "integer" : "real");
        run(name, na, nb, sa, sb, c, NULL, NULL);
    }

    /* equal masses on both sides (an assignment: every basis highly degenerate) */
    {
        int n = 200;
        masses(sa, n, 0, 1);
        masses(sb, n, 0, 1);
        for (int i = 0; i < n; i++) {
            dir(20 * IP_DEG * sqrt(u01()), 2 * IP_PI * u01(), pa[i]);
            dir(20 * IP_DEG * sqrt(u01()), 2 * IP_PI * u01(), pb[i]);
        }
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++)
                c[i * n + j] = sqangle(pa[i], pb[j]);
        run("equal masses 200x200", n, n, sa, sb, c, NULL, NULL);
    }

    /* duplicate points: 40 sites, each repeated 4 times in a and 3 times in b, costs tied */
    {
        int na = 160, nb = 120;
        double site[40][3];
        for (int s = 0; s < 40; s++)
            dir(15 * IP_DEG * u01(), 2 * IP_PI * u01(), site[s]);
        masses(sa, na, 0.1, 0);
        masses(sb, nb, 0, 1);
        for (int i = 0; i < na; i++)
            for (int j = 0; j < nb; j++)
                c[i * nb + j] = sqangle(site[i % 40], site[(j * 7) % 40]);
        run("duplicate points 160x120", na, nb, sa, sb, c, NULL, NULL);
    }

    /* one row, one column: the plan is forced; 1×1 */
    {
        int n = 150;
        masses(sb, n, 0.2, 0);
        double one = 1, ref = 0;
        for (int j = 0; j < n; j++)
            c[j] = u01(), ref += sb[j] * c[j];
        ip_pent *e;
        size_t ne;
        double cost;
        CHECK(gn_ip_emd(&one, 1, sb, (size_t)n, c, &e, &ne, &cost) == 0);
        CHECK_NEAR(cost, ref, 1e-12, 1e-15);
        check_plan("one row", 1, n, &one, sb, c, e, ne, cost);
        free(e);
        CHECK(gn_ip_emd(sb, (size_t)n, &one, 1, c, &e, &ne, &cost) == 0);
        CHECK_NEAR(cost, ref, 1e-12, 1e-15);
        check_plan("one column", n, 1, sb, &one, c, e, ne, cost);
        free(e);
        double c11 = 0.25;
        CHECK(gn_ip_emd(&one, 1, &one, 1, &c11, &e, &ne, &cost) == 0);
        CHECK(ne == 1 && e[0].a == 0 && e[0].b == 0);
        CHECK_NEAR(cost, 0.25, 1e-15, 0);
        free(e);
    }

    /* a plan between two lobe sets with the same specular direction (no rotation): the cost
     * matrix is rebuilt here (squared angle + Δσ²) for the certificate; identical sets
     * give cost 0 */
    {
        enum { NL = 180, NM = 210 };
        static ip_lobe la[NL], lb[NM];
        double ta = 0, tb = 0;
        for (int i = 0; i < NL; i++) {
            dir(30 * IP_DEG * sqrt(u01()), 2 * IP_PI * u01(), la[i].c);
            la[i].sig = 0.02 + 0.1 * u01();
            la[i].m = u01() * u01();
            ta += la[i].m;
        }
        for (int j = 0; j < NM; j++) {
            dir(30 * IP_DEG * sqrt(u01()), 2 * IP_PI * u01(), lb[j].c);
            lb[j].sig = 0.02 + 0.1 * u01();
            lb[j].m = u01();
            tb += lb[j].m;
        }
        ip_dsf a = {.l = la, .n = NL, .vtot = ta}, b = {.l = lb, .n = NM, .vtot = tb};
        double sp[3] = {0, 0, 1};
        ip_plan p;
        CHECK(gn_ip_plan_dsf(&a, &b, sp, sp, &p) == 0);
        for (int i = 0; i < NL; i++)
            sa[i] = la[i].m / ta;
        for (int j = 0; j < NM; j++)
            sb[j] = lb[j].m / tb;
        for (int i = 0; i < NL; i++)
            for (int j = 0; j < NM; j++) {
                double ds = la[i].sig - lb[j].sig;
                c[i * NM + j] = sqangle(la[i].c, lb[j].c) + ds * ds;
            }
        check_plan("lobe sets 180x210", NL, NM, sa, sb, c, p.e, p.n, p.cost);
        CHECK(p.offa && p.offa[NL] == p.n && p.offb[NM] == p.n);
        gn_ip_plan_free(&p);
        CHECK(gn_ip_plan_dsf(&b, &b, sp, sp, &p) == 0);
        CHECK_NEAR(p.cost, 0, 0, 1e-14);
        CHECK(p.n == NM);
        gn_ip_plan_free(&p);
    }
    return check_done("test_emd_cert");
}
