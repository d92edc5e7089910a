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
    tth_set h;
    CHECK(tth_make_n(&h, &TT_ANISO, GN_PART_RF, 16, 77.5, 400, 0x5eedull) == 0);
    double ra, rb, fa, fb;
    tth_score(&t, GN_PART_RF, &h, 90, &ra, &rb, NULL);
    tth_score(&flat, GN_PART_RF, &h, 90, &fa, &fb, NULL);
    tth_free(&h);
    double ec = fmax(ra, rb), ef = fmax(fa, fb);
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
    return check_done("test_ttree_nodecap");
}
