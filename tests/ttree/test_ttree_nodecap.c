/* test_ttree_nodecap.c — the builder's memory bound (gn_ttree_opts.max_master_nodes): a
 * TT4 of the anisotropic GGX model refined toward an unreachable budget with local
 * refinement to 2^6 — the case that grew without end on a measured source — stays within
 * the node cap (plus the always-split top levels), says so in the stats, and still gives a
 * usable tree: its held-out error against the long-double reference (tests/bsdf
 * bsdf_ref.h via tt_heldout.h, independent of the builder) is below 1 (better than no
 * tree) and not far from a plain 2^3 tree's (a master cut off at its cap is refined
 * unevenly: the cells built first get the nodes). Without the cap the same build needs more nodes
 * than the cap. */
#include "tt_common.h"
#include "tt_heldout.h"

/* Held-out relative RMS, the worse argument order, of rf trees a and b against the
 * long-double reference of model p: 16 incidences up to 77.5°, 400 pairs each. */
static void score_two(const gn_ttree *a, const gn_ttree *b, const gn_walter_params *p,
                      uint64_t seed, double *ea, double *eb)
{
    tth_set h;
    CHECK(tth_make_n(&h, p, GN_PART_RF, 16, 77.5, 400, seed) == 0);
    double a1, a2, b1, b2;
    tth_score(a, GN_PART_RF, &h, 90, &a1, &a2, NULL);
    tth_score(b, GN_PART_RF, &h, 90, &b1, &b2, NULL);
    tth_free(&h);
    *ea = fmax(a1, a2);
    *eb = fmax(b1, b2);
}

/* A refinement that would reach the cap is not started. The chooser's refinements of a
 * TT3 of the isotropic model to a budget it meets: without a cap they end at N nodes (the
 * last one about 4 × the one before). With the cap at 0.9 N the chooser stops one
 * refinement short instead of cutting the last one off part way: the master is not capped,
 * holds less than N / 2 nodes (a quarter, by the growth), and its tree meets the budget
 * against the long-double reference about as well as the fully refined one's. */
static void refine_short_of_cap(void)
{
    gn_walter iso;
    CHECK(gn_walter_init(&iso, &TT_ISO, NULL) == 0);
    gn_bsdf_src src;
    gn_walter_src(&iso, &src);
    gn_err e = {0};
    gn_ttree_opts o;
    gn_ttree_opts_default(&o);
    o.rank = 3;
    o.error_budget = 0.05;
    o.max_master_nodes = 0;
    gn_ttree full, cut;
    gn_ttree_init(&full, 3);
    gn_ttree_init(&cut, 3);
    gn_ttree_stats sf, sc;
    CHECK_MSG(gn_ttree_build(&full, GN_PART_RF, &src, &o, &sf, &e) == 0, "%s", e.msg);
    o.max_master_nodes = (size_t)(0.9 * (double)sf.master_nodes);
    CHECK_MSG(gn_ttree_build(&cut, GN_PART_RF, &src, &o, &sc, &e) == 0, "%s", e.msg);
    double ef, ec;
    score_two(&full, &cut, &TT_ISO, 0x1507ull, &ef, &ec);
    printf("TT3 to 0.05: unbounded %zu master nodes (sample tolerance %.3g), %zu bytes, rel RMS "
           "%.4f; cap %zu: %zu nodes (%.3g), capped %d, %zu bytes, %.4f\n",
           sf.master_nodes, sf.sample_tolerance, sf.text_bytes, ef, o.max_master_nodes,
           sc.master_nodes, sc.sample_tolerance, sc.master_capped, sc.text_bytes, ec);
    CHECK_MSG(sf.sample_tolerance < 0.3 * 2 * o.error_budget, "the chooser did not refine twice");
    CHECK_MSG(sc.master_capped == 0, "the last refinement ran into the cap");
    CHECK(sc.master_nodes < sf.master_nodes / 2);
    CHECK(sc.sample_tolerance > 3 * sf.sample_tolerance);
    CHECK_MSG(ec < ef + 0.01, "the shorter refinement's tree %.4f, full %.4f", ec, ef);
    gn_ttree_free(&full);
    gn_ttree_free(&cut);
}

int main(void)
{
    gn_walter an;
    CHECK(gn_walter_init(&an, &TT_ANISO, NULL) == 0);
    gn_bsdf_src src;
    gn_walter_src(&an, &src);
    gn_err e = {0};
    const size_t cap = 20000;

    gn_ttree_opts o;
    gn_ttree_opts_default(&o);
    o.rank = 4;
    o.max_lg = 3;
    o.deep_lg = 6;
    o.error_budget = 0.001; /* not reachable: the chooser refines as far as it may */
    o.max_master_nodes = cap;
    gn_ttree t, flat;
    gn_ttree_init(&t, 4);
    gn_ttree_init(&flat, 4);
    gn_ttree_stats st;
    CHECK_MSG(gn_ttree_build(&t, GN_PART_RF, &src, &o, &st, &e) == 0, "%s", e.msg);
    /* the levels above min_lg (3) split regardless: 1 + 16 + 256 + 4096 nodes */
    size_t slack = 4369;
    printf("capped build: %zu master nodes (cap %zu), capped %d, %zu bytes\n", st.master_nodes, cap,
           st.master_capped, st.text_bytes);
    CHECK_MSG(st.master_capped == 1, "the cap was not reported");
    CHECK_MSG(st.master_nodes <= cap + slack, "master %zu nodes over the cap %zu", st.master_nodes,
              cap);

    gn_ttree_opts p;
    gn_ttree_opts_default(&p);
    p.rank = 4;
    p.max_lg = 3;
    p.tolerance = 0;
    gn_ttree_stats sf;
    CHECK_MSG(gn_ttree_build(&flat, GN_PART_RF, &src, &p, &sf, &e) == 0, "%s", e.msg);
    CHECK(sf.master_capped == 0);
    double ec, ef;
    score_two(&t, &flat, &TT_ANISO, 0x5eedull, &ec, &ef);
    printf("held-out rel RMS: capped %.3f, plain 2^3 %.3f\n", ec, ef);
    CHECK_MSG(isfinite(ec) && ec < 1 && st.text_bytes > 0, "capped tree: rel RMS %.3f, %zu bytes",
              ec, st.text_bytes);
    CHECK_MSG(ec < ef + 0.05, "capped tree %.3f far worse than plain 2^3 %.3f", ec, ef);

    /* without the bound the same request needs more nodes (the cap did bind) */
    o.max_master_nodes = 0;
    o.max_bytes = 100000; /* keep this build's time bounded by its size, not its nodes */
    gn_ttree u;
    gn_ttree_init(&u, 4);
    gn_ttree_stats su;
    CHECK_MSG(gn_ttree_build(&u, GN_PART_RF, &src, &o, &su, &e) == 0, "%s", e.msg);
    printf("uncapped: %zu master nodes\n", su.master_nodes);
    CHECK(su.master_capped == 0);
    CHECK_MSG(su.master_nodes > cap + slack, "uncapped master %zu nodes: the cap never bound",
              su.master_nodes);
    gn_ttree_free(&t);
    gn_ttree_free(&flat);
    gn_ttree_free(&u);
    refine_short_of_cap();
    return check_done("test_ttree_nodecap");
}
