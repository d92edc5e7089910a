/* test_ttree_tt4.c — TT4 trees of an anisotropic GGX reflection (αx 0.05, αy 0.2, the aniso
 * set of tests/data/gen_mountain.c) against independent references: exact reciprocity
 * (bitwise equal RADIANCE-style lookups in both argument orders at random pairs); held-out
 * relative RMS (tt_heldout.h, truth from the long-double bsdf_ref.h) of an adaptive tree
 * limited to the bytes of a uniform 2^4 tree, which itself fails the bound; directional
 * albedo (Σ cell mean × π·area) against gn_walter_albedo's quadrature, both averaged over
 * an incident cell (energy conservation); memory bounded by the node count. */
#include "tt_common.h"
#include "tt_heldout.h"

static uint64_t rs = 0x9E3779B97F4A7C15ull;

static void rdir_front(double v[3])
{
    double z = tth_rnd(&rs), p = 2 * M_PI * tth_rnd(&rs), r = sqrt(1 - z * z);
    v[0] = r * cos(p), v[1] = r * sin(p), v[2] = z;
}

int main(void)
{
    gn_walter w;
    gn_bsdf_src src;
    gn_ttree_opts o;
    tt_setup(&TT_ANISO, 4, &w, &src, &o);
    gn_err e = { 0 };

    /* the uniform reference: 2^4 per dimension, every varying cell kept */
    gn_ttree u;
    gn_ttree_init(&u, 4);
    gn_ttree_stats su;
    o.max_lg = 4;
    o.tolerance = 0;
    CHECK_MSG(gn_ttree_build(&u, GN_PART_RF, &src, &o, &su, &e) == 0, "%s", e.msg);
    CHECK(su.max_lg == 4 && su.values >= 60000);

    /* adaptive: 2^5 where it pays, no more bytes than the uniform tree */
    gn_ttree t;
    gn_ttree_init(&t, 4);
    gn_ttree_stats st;
    o.max_lg = 5;
    o.tolerance = -1;
    o.error_budget = 0.3;
    o.max_bytes = su.text_bytes;
    tt_prog pg = { .monotone = 1 };
    o.progress = tt_prog_cb;
    o.progress_ctx = &pg;
    CHECK_MSG(gn_ttree_build(&t, GN_PART_RF, &src, &o, &st, &e) == 0, "%s", e.msg);
    CHECK(pg.calls > 2 && pg.monotone && pg.last == 1.0);
    CHECK(st.text_bytes <= su.text_bytes && st.max_lg == 5);

    tth_set h;
    CHECK(tth_make(&h, &TT_ANISO, GN_PART_RF, 2000, 0xA5A5ull) == 0);
    double ra, rb, ua, ub, gap;
    tth_score(&t, GN_PART_RF, &h, 77.5, &ra, &rb, &gap);
    tth_score(&u, GN_PART_RF, &h, 77.5, &ua, &ub, NULL);
    fprintf(stderr, "TT4 adaptive 2^5: %zu bytes, %.2f s, est %.3f, held-out (θi ≤ 77.5) %.4f / "
                    "%.4f, gap %.3g; uniform 2^4: %zu bytes, %.4f / %.4f; master %zu nodes, "
                    "work %zu kB\n",
            st.text_bytes, st.seconds, st.est_rel_rms, ra, rb, gap, su.text_bytes, ua, ub,
            st.master_nodes, st.work_bytes >> 10);
    const double bound = 0.8;
    CHECK(fmax(ra, rb) < bound);
    CHECK(fmax(ua, ub) > bound);
    CHECK(st.recip_gap == 0);
    CHECK(st.work_bytes < 64 * st.master_nodes + ((size_t)8 << 20));

    /* exact reciprocity: bitwise equal lookups in both orders */
    long same = 0, nonzero = 0, n = 200000;
    for (long k = 0; k < n; k++) {
        double i[3], v[3];
        rdir_front(i);
        rdir_front(v);
        double a = tth_query(&t, GN_PART_RF, i, v), b = tth_query(&t, GN_PART_RF, v, i);
        same += a == b;
        nonzero += a > 0;
    }
    fprintf(stderr, "reciprocity: %ld of %ld pairs bitwise equal (%ld non-zero)\n", same, n,
            nonzero);
    CHECK(same == n && nonzero > n / 2);

    /* albedo: (1) over the level-3 incident cell holding i — the builder always splits
     * down to level 3, so no merged block straddles it and Σ cell mean × π·area must keep
     * the energy (8 × 8 sub-positions, 2 %); (2) over the level-5 cell, where merged blocks
     * spanning several incident cells redistribute it (4 × 4, 6 %) */
    static const double ths[] = { 0, 30, 45, 60, 75 };
    for (int lev = 3; lev <= 5; lev += 2) {
        int ns = lev == 3 ? 8 : 4;
        double cw = ldexp(1.0, -lev);
        for (int k = 0; k < 5; k++) {
            double th = ths[k] * M_PI / 180, ph = 30 * M_PI / 180, c[2];
            gn_sc_disk_to_square(-sin(th) * cos(ph), -sin(th) * sin(ph), c);
            double c0 = floor(c[0] / cw) * cw, c1 = floor(c[1] / cw) * cw, a = 0, want = 0;
            for (int j = 0; j < ns * ns; j++) {
                double x[2] = { c0 + ((j / ns) + 0.5) * cw / ns, c1 + ((j % ns) + 0.5) * cw / ns };
                double d[2];
                gn_sc_square_to_disk(x[0], x[1], d);
                double i[3] = { -d[0], -d[1], sqrt(fmax(0, 1 - d[0] * d[0] - d[1] * d[1])) };
                double R, T;
                CHECK(gn_walter_albedo(&w, i, 64, &R, &T) == 0);
                want += R / (ns * ns);
                a += tt_tree_albedo(&t, x, 128) / (ns * ns);
            }
            fprintf(stderr, "  level-%d cell of θi %2.0f: tree %.5f, quadrature %.5f (%+.2f %%)\n",
                    lev, ths[k], a, want, 100 * (a / want - 1));
            CHECK_NEAR(a, want, lev == 3 ? 0.02 : 0.06, 1e-4);
        }
    }
    tth_free(&h);
    gn_ttree_free(&t);
    gn_ttree_free(&u);
    return check_done("test_ttree_tt4");
}
