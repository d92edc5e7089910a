/* test_ttree_small.c — small, fast tensor-tree builds (also run under ASan/UBSan): option
 * errors name the field; back-side parts (rb, tb) are read where the reader looks for
 * them (exact reciprocity of a TT4 rb tree on back-side pairs, the tb tree's albedo from
 * the back against gn_walter_albedo); the stats agree with the tree (text bytes, values,
 * depth); one thread gives the same tree as two. */
#include "tt_common.h"
#include "tt_heldout.h"

static uint64_t rs = 0x1234567ull;

static void rdir_side(double z, double v[3])
{
    double c = tth_rnd(&rs), p = 2 * M_PI * tth_rnd(&rs), r = sqrt(1 - c * c);
    v[0] = r * cos(p), v[1] = r * sin(p), v[2] = z * c;
}

static int same_tree(const gn_ttree *a, const gn_ttree *b)
{
    if (a->nnodes != b->nnodes || a->nval != b->nval)
        return 0;
    for (size_t k = 0; k < a->nnodes; k++)
        if (a->kid[k] != b->kid[k] || a->lg[k] != b->lg[k] || a->off[k] != b->off[k])
            return 0;
    return memcmp(a->val, b->val, a->nval * sizeof *a->val) == 0;
}

int main(void)
{
    gn_walter iso, an;
    CHECK(gn_walter_init(&iso, &TT_ISO, NULL) == 0);
    CHECK(gn_walter_init(&an, &TT_ANISO, NULL) == 0);
    gn_bsdf_src siso, san;
    gn_walter_src(&iso, &siso);
    gn_walter_src(&an, &san);
    gn_ttree_opts o;
    gn_ttree_opts_default(&o);
    gn_ttree t;
    gn_ttree_init(&t, 4);
    gn_err e = { 0 };

    /* option errors */
    o.rank = 5;
    CHECK(gn_ttree_build(&t, GN_PART_RF, &siso, &o, NULL, &e) == GN_EINVAL);
    CHECK(strstr(e.msg, "rank") != NULL);
    gn_err_clear(&e);
    o.rank = 4;
    o.max_lg = 9;
    CHECK(gn_ttree_build(&t, GN_PART_RF, &siso, &o, NULL, &e) == GN_ERANGE);
    CHECK(strstr(e.msg, "max_lg") != NULL);
    gn_err_clear(&e);
    o.max_lg = 3;
    o.error_budget = 0;
    CHECK(gn_ttree_build(&t, GN_PART_RF, &siso, &o, NULL, &e) == GN_ERANGE);
    CHECK(strstr(e.msg, "error_budget") != NULL);
    gn_err_clear(&e);
    gn_bsdf_src none = { 0 };
    o.error_budget = 0.05;
    CHECK(gn_ttree_build(&t, GN_PART_RF, &none, &o, NULL, &e) == GN_EINVAL);
    gn_err_clear(&e);

    /* TT4 rb of the anisotropic model: exact reciprocity on back-side pairs */
    gn_ttree_stats st;
    o.max_lg = 3;
    o.tolerance = 0;
    o.nthreads = 2;
    CHECK(gn_ttree_build(&t, GN_PART_RB, &san, &o, &st, &e) == 0);
    CHECK(st.values == t.nval && st.nodes == t.nnodes && st.max_lg == 3);
    CHECK(st.text_bytes == gn_ttree_text_bytes(&t));
    long same = 0, nz = 0, front = 0;
    for (int k = 0; k < 20000; k++) {
        double i[3], v[3];
        rdir_side(-1, i);
        rdir_side(-1, v);
        double a = tth_query(&t, GN_PART_RB, i, v), b = tth_query(&t, GN_PART_RB, v, i);
        same += a == b;
        nz += a > 0;
        i[2] = -i[2];
        front += tth_query(&t, GN_PART_RB, i, v) != 0; /* wrong side: 0 */
    }
    CHECK(same == 20000 && nz > 10000 && front == 0);
    /* one thread builds the same tree */
    gn_ttree t1;
    gn_ttree_init(&t1, 4);
    o.nthreads = 1;
    CHECK(gn_ttree_build(&t1, GN_PART_RB, &san, &o, NULL, &e) == 0);
    CHECK(same_tree(&t, &t1));
    gn_ttree_free(&t1);

    /* TT4 tb of walter-iso (light from the back, out front): albedo at normal incidence
     * from the back against the quadrature, over the central incident cell */
    o.max_lg = 4;
    o.nthreads = 2;
    CHECK(gn_ttree_build(&t, GN_PART_TB, &siso, &o, &st, &e) == 0);
    double a = 0, want = 0;
    for (int j = 0; j < 4; j++) {
        double x[2] = { 0.5 + ((j / 2) + 0.5) / 64, 0.5 + ((j % 2) + 0.5) / 64 }, d[2];
        gn_sc_square_to_disk(x[0], x[1], d);
        double i[3] = { -d[0], -d[1], -sqrt(1 - d[0] * d[0] - d[1] * d[1]) }, R, T;
        CHECK(gn_walter_albedo(&iso, i, 64, &R, &T) == 0);
        want += T / 4;
        a += tt_tree_albedo(&t, x, 64) / 4;
    }
    fprintf(stderr, "tb from the back at normal incidence: tree %.5f, quadrature %.5f\n", a, want);
    CHECK_NEAR(a, want, 0.03, 1e-4);
    gn_ttree_free(&t);

    /* TT3 auto on a small budget: the stats match the tree */
    gn_ttree_init(&t, 3);
    o.rank = 3;
    o.max_lg = 7;
    o.tolerance = -1;
    o.error_budget = 0.3;
    CHECK(gn_ttree_build(&t, GN_PART_RF, &siso, &o, &st, &e) == 0);
    CHECK(st.text_bytes == gn_ttree_text_bytes(&t) && st.values == t.nval);
    CHECK(st.est_rel_rms <= 0.3 && st.max_lg <= 7 && st.tolerance > 0);
    gn_ttree_free(&t);
    return check_done("test_ttree_small");
}
