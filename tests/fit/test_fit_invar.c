/* test_fit_invar.c — why the reduced problem is the right one (issue §4, notes §1):
 * scaling ηi and ηo together, or changing f0t at fixed kst·(1−f0t), leaves the model
 * unchanged (test_fit_rank.c shows the consequence on data: the naive problem is
 * rank-deficient). Data-free; also the building blocks:
 * the exact NNLS against a brute-force projected-gradient solve, the k-d tree's kNN
 * against a linear scan, and the solid-angle weights summing to the covered solid angle. */
#include "fitdata.h"
#include "../../fit/internal.h"

static double urand(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) * 0x1.0p-53;
}

static void check_invariances(void)
{
    gn_walter_params p = {0};
    p.model = GN_MODEL_WALTER;
    p.kd = 0.02, p.ksr = 0.9, p.f0r = 0.04, p.alpha_r = p.alpha_rx = p.alpha_ry = 0.08;
    p.kst = 0.85, p.f0t = 0.04, p.alpha_t = 0.15, p.eta_i = 1.0, p.eta_o = 1.5;
    gn_walter_params q = p, u = p;
    q.eta_i *= 1.37, q.eta_o *= 1.37;              /* ratio unchanged */
    u.f0t = 0.3, u.kst = p.kst * (1 - p.f0t) / (1 - u.f0t); /* kst(1−f0t) unchanged */
    gn_err e;
    gn_err_clear(&e);
    uint64_t s = 42;
    double worst_eta = 0, worst_f0t = 0;
    int nz = 0;
    for (int k = 0; k < 20000; k++) {
        double ti = 89.0 * urand(&s), to = 180.0 * urand(&s);
        double i[3], o[3];
        gn_dir_from_pab(ti, 360 * urand(&s), i);
        gn_dir_from_pab(to, 360 * urand(&s), o);
        double f, g, h;
        CHECK(gn_walter_eval(&p, i, o, &f, &e) == 0);
        CHECK(gn_walter_eval(&q, i, o, &g, &e) == 0);
        CHECK(gn_walter_eval(&u, i, o, &h, &e) == 0);
        if (f > 0) {
            nz++;
            worst_eta = fmax(worst_eta, fabs(g - f) / f);
            worst_f0t = fmax(worst_f0t, fabs(h - f) / f);
        }
    }
    fprintf(stderr, "invariances over %d pairs: eta scaling %.2g, f0t at fixed kst(1-f0t) %.2g\n",
            nz, worst_eta, worst_f0t);
    CHECK(nz > 10000);
    CHECK(worst_eta < 1e-11);
    CHECK(worst_f0t < 1e-12);
}

static void check_nnls(void)
{
    uint64_t s = 7;
    double worst = 0;
    for (int trial = 0; trial < 2000; trial++) {
        int m = 1 + trial % GN_NNLS_MAX, nr = 12;
        double A[12 * GN_NNLS_MAX], y[12], G[GN_NNLS_MAX * GN_NNLS_MAX] = {0},
                                           b[GN_NNLS_MAX] = {0};
        for (int r = 0; r < nr; r++) {
            y[r] = urand(&s) - 0.3;
            for (int j = 0; j < m; j++)
                A[r * m + j] = urand(&s) * pow(10.0, 3.0 * (j % 3)); /* badly scaled */
        }
        for (int j = 0; j < m; j++)
            for (int q = 0; q < m; q++)
                for (int r = 0; r < nr; r++)
                    G[j * m + q] += A[r * m + j] * A[r * m + q];
        for (int j = 0; j < m; j++)
            for (int r = 0; r < nr; r++)
                b[j] += A[r * m + j] * y[r];
        double c[GN_NNLS_MAX];
        double obj = gn_nnls(m, G, b, c);
        for (int j = 0; j < m; j++)
            CHECK(c[j] >= 0);
        /* KKT: gradient g = Gc − b ≥ 0, and g_j = 0 where c_j > 0 (relative to scale) */
        for (int j = 0; j < m; j++) {
            double g = -b[j];
            for (int q = 0; q < m; q++)
                g += G[j * m + q] * c[q];
            double sc = sqrt(G[j * m + j]) * 1.0;
            double v = c[j] > 0 ? fabs(g) / sc : fmax(0.0, -g) / sc;
            worst = fmax(worst, v);
        }
        (void)obj;
    }
    fprintf(stderr, "nnls: worst scaled KKT violation %.2g over 2000 problems\n", worst);
    CHECK(worst < 1e-8);
}

/* Brute force: the 8 smallest squared distances from point q to the others, ascending. */
static void brute8(const double *p, size_t n, size_t q, double best[8])
{
    int nb = 0;
    for (size_t j = 0; j < n; j++) {
        if (j == q)
            continue;
        double dx = p[3 * j] - p[3 * q], dy = p[3 * j + 1] - p[3 * q + 1],
               dz = p[3 * j + 2] - p[3 * q + 2], dd = dx * dx + dy * dy + dz * dz;
        int k;
        if (nb < 8)
            k = nb++;
        else if (dd < best[7])
            k = 7;
        else
            continue;
        while (k > 0 && best[k - 1] > dd) {
            best[k] = best[k - 1];
            k--;
        }
        best[k] = dd;
    }
}

static void check_kdtree(void)
{
    uint64_t s = 9;
    size_t n = 3000;
    double *p = malloc(3 * n * sizeof *p);
    for (size_t j = 0; j < 3 * n; j++)
        p[j] = urand(&s);
    gn_kdtree *t = NULL;
    CHECK(gn_kdtree_build(&t, p, n) == 0);
    int bad = 0;
    for (size_t q = 0; q < n; q += 7) {
        size_t idx[8];
        double d2[8];
        int m = gn_kdtree_knn(t, &p[3 * q], (long)q, 8, idx, d2);
        CHECK(m == 8);
        double best[8];
        brute8(p, n, q, best);
        for (int k = 0; k < 8; k++)
            bad += fabs(best[k] - d2[k]) > 1e-15;
    }
    CHECK(bad == 0);
    /* the tree's own points by storage position: the same distances as the brute force,
     * the query point itself excluded */
    const size_t *ord = gn_kdtree_order(t);
    int bad_at = 0, self_at = 0, nat = 0;
    for (size_t pos = 0; pos < n; pos += 5) {
        size_t q = ord[pos], idx[8];
        double d2[8], best[8];
        int m = gn_kdtree_knn_at(t, pos, 8, idx, d2);
        CHECK(m == 8);
        brute8(p, n, q, best);
        for (int k = 0; k < 8; k++) {
            bad_at += fabs(best[k] - d2[k]) > 1e-15;
            self_at += idx[k] == q;
        }
        nat++;
    }
    CHECK(nat == 600);
    CHECK(bad_at == 0);
    CHECK(self_at == 0);
    gn_kdtree_free(t);
    free(p);
}

static void check_weights(void)
{
    /* uniform directions over a hemisphere cap to 85°: Σw ≈ 2π(1 − cos 85°) */
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_err e;
    gn_err_clear(&e);
    int gid;
    CHECK(gn_fit_data_group(&d, 30, 0, 'r', &gid, &e) == 0);
    uint64_t s = 3;
    double zmin = cos(85 * M_PI / 180);
    for (int k = 0; k < 20000; k++) {
        double z = zmin + (1 - zmin) * urand(&s), ph = 360 * urand(&s);
        CHECK(gn_fit_data_add(&d, gid, acos(z) * 180 / M_PI, ph, 1.0, GN_FIT_BSDF, &e) == 0);
    }
    /* plus a dense zoom patch that must not gain weight: 5000 points within 1° */
    for (int k = 0; k < 5000; k++)
        CHECK(gn_fit_data_add(&d, gid, 30 + urand(&s), 180 + urand(&s), 1.0, GN_FIT_BSDF, &e) ==
              0);
    CHECK(gn_fit_data_add(&d, gid, NAN, 0, 1, GN_FIT_BSDF, &e) == 0);
    CHECK(gn_fit_data_add(&d, gid, 120, 0, 1, GN_FIT_BSDF, &e) == 0); /* wrong side */
    CHECK(d.dropped_nonfinite == 1 && d.dropped_side == 1);
    CHECK(gn_fit_data_weights(&d, 8, &e) == 0);
    double sum = 0, patch = 0;
    for (size_t j = 0; j < d.n; j++) {
        sum += d.s[j].w;
        if (j >= 20000)
            patch += d.s[j].w;
    }
    double area = 2 * M_PI * (1 - zmin);
    fprintf(stderr, "weights: sum %.4f sr vs %.4f sr covered; zoom patch %.3g sr\n", sum, area,
            patch);
    CHECK(fabs(sum - area) / area < 0.15);
    CHECK(patch < 0.01);
    gn_fit_data_cut_grazing(&d, 60);
    CHECK(d.dropped_grazing > 0);
    for (size_t j = 0; j < d.n; j++)
        CHECK(d.s[j].o[2] >= cos(60 * M_PI / 180) - 1e-12);
    gn_fit_data_free(&d);
}

int main(void)
{
    check_invariances();
    check_nnls();
    check_kdtree();
    check_weights();
    return check_done("test_fit_invar");
}
