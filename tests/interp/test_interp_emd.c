/* test_interp_emd.c — the exact transport of interp/plan.c against a second, brute-force
 * method: on tiny problems every choice of na + nb − 1 cells that forms a spanning tree
 * of the row/column graph is a candidate basis; its flows follow by peeling leaves, and
 * the cheapest non-negative one is the LP optimum (an LP attains its optimum at a basic
 * feasible solution). Also: the marginals, at most na + nb − 1 non-zeros, a case known in
 * closed form (1-D points with squared distance: the monotone matching), degenerate
 * masses, and a plan between two lobe sets. */
#include "check.h"
#include "internal.h"

#include <stdint.h>

static uint64_t rs = 0x9E3779B97F4A7C15ull;
static double u01(void)
{
    rs = rs * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(rs >> 11) * 0x1.0p-53;
}

/* Flows of the basis cells[] (B = na + nb − 1) by leaf peeling; 0 and the flows when the
 * cells form a spanning tree, −1 otherwise. */
static int tree_flows(const int *ci, const int *cj, int B, int na, int nb, const double *sa,
                      const double *sb, double *f)
{
    int V = na + nb;
    double rem[16];
    int alive[16], deg[16];
    for (int v = 0; v < V; v++)
        rem[v] = v < na ? sa[v] : sb[v - na], deg[v] = 0;
    for (int k = 0; k < B; k++)
        alive[k] = 1, deg[ci[k]]++, deg[na + cj[k]]++;
    for (int step = 0; step < B; step++) {
        int leaf = -1, cell = -1;
        for (int v = 0; v < V && leaf < 0; v++)
            if (deg[v] == 1)
                leaf = v;
        if (leaf < 0)
            return -1; /* a cycle */
        for (int k = 0; k < B; k++)
            if (alive[k] && (ci[k] == leaf || na + cj[k] == leaf))
                cell = k;
        int other = ci[cell] == leaf ? na + cj[cell] : ci[cell];
        f[cell] = rem[leaf];
        rem[other] -= rem[leaf];
        rem[leaf] = 0;
        alive[cell] = 0;
        deg[leaf]--;
        deg[other]--;
    }
    return 0;
}

static double brute(int na, int nb, const double *sa, const double *sb, const double *c)
{
    int N = na * nb, B = na + nb - 1;
    double best = INFINITY;
    for (uint32_t mask = 0; mask < (1u << N); mask++) {
        if (__builtin_popcount(mask) != B)
            continue;
        int ci[16], cj[16], k = 0;
        for (int q = 0; q < N; q++)
            if (mask & (1u << q))
                ci[k] = q / nb, cj[k] = q % nb, k++;
        double f[16];
        if (tree_flows(ci, cj, B, na, nb, sa, sb, f))
            continue;
        double cost = 0;
        int feas = 1;
        for (int q = 0; q < B; q++) {
            if (f[q] < -1e-12)
                feas = 0;
            cost += f[q] * c[ci[q] * nb + cj[q]];
        }
        if (feas && cost < best)
            best = cost;
    }
    return best;
}

static void random_masses(double *s, int n, int zeros)
{
    double t = 0;
    for (int k = 0; k < n; k++)
        s[k] = (zeros && u01() < 0.2) ? 0 : 0.05 + u01(), t += s[k];
    if (t == 0)
        s[0] = t = 1;
    for (int k = 0; k < n; k++)
        s[k] /= t;
}

static void check_solution(int na, int nb, const double *sa, const double *sb, const double *c,
                           const ip_pent *e, size_t n, double cost)
{
    double ra[64] = {0}, rb[64] = {0}, cs = 0;
    CHECK(n <= (size_t)(na + nb - 1));
    for (size_t k = 0; k < n; k++) {
        CHECK(e[k].a >= 0 && e[k].a < na && e[k].b >= 0 && e[k].b < nb && e[k].m > 0);
        ra[e[k].a] += e[k].m;
        rb[e[k].b] += e[k].m;
        cs += e[k].m * c[e[k].a * nb + e[k].b];
    }
    for (int i = 0; i < na; i++)
        CHECK_NEAR(ra[i], sa[i], 0, 1e-12);
    for (int j = 0; j < nb; j++)
        CHECK_NEAR(rb[j], sb[j], 0, 1e-12);
    CHECK_NEAR(cs, cost, 1e-12, 1e-15);
}

int main(void)
{
    /* random small problems: 2×2 … 3×4 against the brute-force LP */
    int sizes[][2] = {{2, 2}, {2, 3}, {3, 2}, {3, 3}, {3, 4}, {4, 3}, {1, 4}, {4, 1}};
    int nbad = 0;
    for (int s = 0; s < 8; s++)
        for (int rep = 0; rep < 60; rep++) {
            int na = sizes[s][0], nb = sizes[s][1];
            double sa[8], sb[8], c[64];
            random_masses(sa, na, rep % 3 == 0);
            random_masses(sb, nb, rep % 5 == 0);
            for (int k = 0; k < na * nb; k++)
                c[k] = rep % 4 == 0 ? (double)(int)(4 * u01()) : u01(); /* ties too */
            ip_pent *e;
            size_t n;
            double cost;
            CHECK(gn_ip_emd(sa, (size_t)na, sb, (size_t)nb, c, &e, &n, &cost) == 0);
            double ref = brute(na, nb, sa, sb, c);
            if (!(fabs(cost - ref) <= 1e-12 + 1e-10 * ref))
                nbad++, fprintf(stderr, "%dx%d rep %d: emd %.17g brute %.17g\n", na, nb, rep, cost,
                                ref);
            check_solution(na, nb, sa, sb, c, e, n, cost);
            free(e);
        }
    CHECK_MSG(nbad == 0, "%d problems off the brute-force optimum", nbad);

    /* 1-D points, squared distance: the optimal plan is the monotone (quantile) matching;
     * its cost is computed here by merging the two cumulative distributions */
    for (int rep = 0; rep < 20; rep++) {
        enum { NA = 40, NB = 55 };
        double xa[NA], xb[NB], sa[NA], sb[NB], c[NA * NB];
        for (int k = 0; k < NA; k++)
            xa[k] = k + 0.3 * u01();
        for (int k = 0; k < NB; k++)
            xb[k] = 0.8 * k + 5 * u01() * (k == 0) + 0.2 * u01();
        for (int k = 1; k < NB; k++)
            if (xb[k] < xb[k - 1])
                xb[k] = xb[k - 1] + 0.01;
        random_masses(sa, NA, 0);
        random_masses(sb, NB, 0);
        for (int i = 0; i < NA; i++)
            for (int j = 0; j < NB; j++)
                c[i * NB + j] = (xa[i] - xb[j]) * (xa[i] - xb[j]);
        double ref = 0, ra = sa[0], rb = sb[0];
        int i = 0, j = 0;
        while (i < NA && j < NB) {
            double f = ra < rb ? ra : rb;
            ref += f * c[i * NB + j];
            ra -= f;
            rb -= f;
            if (ra <= 1e-15 && i < NA - 1)
                ra += sa[++i];
            else if (rb <= 1e-15 && j < NB - 1)
                rb += sb[++j];
            else if (ra <= 1e-15 && rb <= 1e-15)
                break;
        }
        ip_pent *e;
        size_t n;
        double cost;
        CHECK(gn_ip_emd(sa, NA, sb, NB, c, &e, &n, &cost) == 0);
        CHECK_NEAR(cost, ref, 1e-9, 1e-14);
        check_solution(NA, NB, sa, sb, c, e, n, cost);
        free(e);
    }

    /* a plan between two lobe sets: the identity when the sets coincide (cost 0), and the
     * row sums are the lobe fractions */
    {
        ip_lobe la[5];
        for (int k = 0; k < 5; k++) {
            double th = 0.1 * k, ph = 0.7 * k;
            la[k] =
                (ip_lobe){{sin(th) * cos(ph), sin(th) * sin(ph), cos(th)}, 0.02 + 0.01 * k, 1 + k};
        }
        ip_dsf a = {.l = la, .n = 5, .vtot = 15};
        double sp[3] = {0, 0, 1};
        ip_plan p;
        CHECK(gn_ip_plan_dsf(&a, &a, sp, sp, &p) == 0);
        CHECK_NEAR(p.cost, 0, 0, 1e-12);
        CHECK(p.n == 5);
        for (size_t k = 0; k < p.n; k++) {
            CHECK(p.e[k].a == p.e[k].b);
            CHECK_NEAR(p.e[k].m, la[p.e[k].a].m / 15, 1e-12, 0);
        }
        gn_ip_plan_free(&p);
    }
    return check_done("test_interp_emd");
}
