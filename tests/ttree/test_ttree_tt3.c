/* test_ttree_tt3.c — TT3 trees of the exact walter-iso model (reflection rf and
 * transmission tf) built by gn_ttree_build with the tolerance chosen for an error budget,
 * judged against independent references: held-out relative RMS of RADIANCE-style
 * lookups (tt_heldout.h: side checks, transmission swap, gn_ttree_pos + lookup) against the
 * long-double textbook model bsdf_ref.h, in both argument orders; a uniform tree of more
 * bytes (fixed max_lg, tolerance 0) fails the same bound; the reciprocity gap of rf; the
 * directional albedo Σ cell mean × projected solid angle against gn_walter_albedo's
 * quadrature at θi up to 80°; the "{ 0 }" upper half of dimension 0; the text length;
 * progress; memory bounded by the node count. */
#include "tt_common.h"
#include "tt_heldout.h"

static void check_tree_shape(const gn_ttree *t)
{
    CHECK(t->nnodes > 9 && t->kid[0] >= 0);
    if (t->nnodes < 9 || t->kid[0] < 0)
        return;
    for (int c = 1; c < 8; c += 2) { /* dim-0 upper half: constant 0 leaves */
        size_t n = (size_t)t->kid[0] + (size_t)c;
        CHECK(t->kid[n] < 0 && t->lg[n] == 0 && t->val[t->off[n]] == 0);
    }
    size_t len = 0;
    char *s = gn_ttree_text(t, &len);
    CHECK(s && len == gn_ttree_text_bytes(t) && strlen(s) == len);
    CHECK(s && strncmp(s, "{ {", 3) == 0);
    free(s);
}

static void one_part(gn_part part, double bound, double uni_lg)
{
    gn_walter w;
    CHECK(gn_walter_init(&w, &TT_ISO, NULL) == 0);
    gn_bsdf_src src;
    gn_walter_src(&w, &src);
    gn_ttree_opts o;
    gn_ttree_opts_default(&o);
    o.rank = 3;
    o.error_budget = 0.15;
    o.nthreads = 2;
    tt_prog pg = { .monotone = 1 };
    o.progress = tt_prog_cb;
    o.progress_ctx = &pg;
    gn_ttree t;
    gn_ttree_init(&t, 3);
    gn_ttree_stats st;
    gn_err e = { 0 };
    int rc = gn_ttree_build(&t, part, &src, &o, &st, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return;
    check_tree_shape(&t);
    CHECK(pg.calls > 2 && pg.monotone && pg.last == 1.0);

    tth_set h;
    CHECK(tth_make(&h, &TT_ISO, part, 2000, 0xC0FFEEull + part) == 0);
    double ra, rb, gap;
    tth_score(&t, part, &h, 90, &ra, &rb, &gap);
    fprintf(stderr, "%s TT3 auto: %zu bytes, %zu values, depth %d, tol %.3g, est %.3f, %.2f s; "
                    "held-out rel RMS %.4f / %.4f (orders), RMS gap %.4f, master %zu nodes, "
                    "work %zu kB\n",
            gn_part_name(part), st.text_bytes, st.values, st.max_lg, st.tolerance,
            st.est_rel_rms, st.seconds, ra, rb, gap, st.master_nodes, st.work_bytes >> 10);
    CHECK_MSG(fmax(ra, rb) < bound, "held-out %.4f / %.4f, bound %.3f", ra, rb, bound);
    CHECK(st.max_lg >= 8); /* refined beyond 2^7 where the lobe is */
    if (part == GN_PART_RF)
        CHECK_MSG(gap < 0.08, "TT3 reciprocity gap %.4f", gap);
    /* memory: O(master nodes), far below a dense 2^(3·depth) array (a master node is 40
     * bytes since it holds its log error too: the pools, the spliced array and the marks
     * and costs come to ~118 bytes a node on tf) */
    CHECK_MSG(st.work_bytes < 128 * st.master_nodes + ((size_t)8 << 20), "work %zu B, %zu nodes",
              st.work_bytes, st.master_nodes);
    CHECK((double)st.master_nodes < 0.01 * ldexp(1.0, 3 * st.max_lg));

    /* directional albedo, Σ cell mean × π·area over the out square against the quadrature
     * albedo, both averaged over an incident column holding θi: (1) the level-4 column (the
     * builder always splits to level 4, so no merged block straddles it: energy kept,
     * 32 sub-columns, 2 %); (2) the level-9 column (8 sub-columns, 3 %: the budget-0.15 tree
     * merges blocks across θi) */
    static const double ths[] = { 0, 30, 60, 75, 80 };
    for (int lev = 4; lev <= 9; lev += 5) {
        int ns = lev == 4 ? 32 : 8;
        double cw = ldexp(1.0, -lev);
        for (int k = 0; k < 5; k++) {
            double th = ths[k] * M_PI / 180, xc = 0.5 - 1e-6 - 0.5 * sin(th);
            double c0 = floor(xc / cw) * cw, a = 0, want = 0;
            for (int j = 0; j < ns; j++) {
                double x0 = c0 + (j + 0.5) * cw / ns, s = 1 - 2e-6 - 2 * x0;
                double i[3] = { -s, 0, sqrt(1 - s * s) }, R, T;
                CHECK(gn_walter_albedo(&w, i, 64, &R, &T) == 0);
                want += (part == GN_PART_RF ? R : T) / ns;
                a += tt_tree_albedo(&t, &x0, 512) / ns;
            }
            fprintf(stderr, "  level-%d column of θi %2.0f: tree %.5f, quadrature %.5f (%+.2f %%)\n",
                    lev, ths[k], a, want, 100 * (a / want - 1));
            CHECK_NEAR(a, want, lev == 4 ? 0.02 : 0.03, 1e-4);
        }
    }

    /* a uniform tree with more bytes fails the bound */
    gn_ttree u;
    gn_ttree_init(&u, 3);
    o.max_lg = (int)uni_lg;
    o.tolerance = 0;
    o.progress = NULL;
    gn_ttree_stats su;
    CHECK(gn_ttree_build(&u, part, &src, &o, &su, &e) == 0);
    double ua, ub;
    tth_score(&u, part, &h, 90, &ua, &ub, NULL);
    fprintf(stderr, "%s TT3 uniform 2^%d: %zu bytes, held-out %.4f / %.4f\n", gn_part_name(part),
            o.max_lg, su.text_bytes, ua, ub);
    CHECK(su.text_bytes > st.text_bytes);
    CHECK(fmax(ua, ub) > bound);
    CHECK(su.max_lg == o.max_lg);
    gn_ttree_free(&u);
    tth_free(&h);
    gn_ttree_free(&t);
}

int main(void)
{
    one_part(GN_PART_RF, 0.15, 6);
    one_part(GN_PART_TF, 0.2, 6);
    return check_done("test_ttree_tt3");
}
