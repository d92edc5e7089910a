/* test_ttree_parts.c — gn_ttree_build_parts (bsdf/ttree_many.c): rf and tf of the walter-iso
 * model built side by side (TT3, the size-bounded choice that gonio ttree makes) and an
 * anisotropic rf with an rb (TT4), each tree node for node and value for value equal to
 * its own gn_ttree_build call; a failing component's error comes back with its message,
 * and n out of range is refused. */
#include "tt_common.h"

#include <string.h>

static int same_tree(const gn_ttree *a, const gn_ttree *b)
{
    if (a->nnodes != b->nnodes || a->nval != b->nval)
        return 0;
    for (size_t k = 0; k < a->nnodes; k++)
        if (a->kid[k] != b->kid[k] || a->lg[k] != b->lg[k] || a->off[k] != b->off[k])
            return 0;
    return memcmp(a->val, b->val, a->nval * sizeof *a->val) == 0;
}

static void pair(const gn_walter_params *p, int rank, gn_part p0, gn_part p1, size_t bound)
{
    gn_walter m;
    CHECK(gn_walter_init(&m, p, NULL) == 0);
    gn_bsdf_src src;
    gn_walter_src(&m, &src);
    gn_ttree_opts o[2];
    gn_part parts[2] = {p0, p1};
    for (int k = 0; k < 2; k++) {
        gn_ttree_opts_default(&o[k]);
        o[k].rank = rank;
        o[k].max_lg = rank == 3 ? 6 : 3;
        o[k].max_bytes = bound;
    }
    gn_ttree a[2], b[2];
    gn_ttree *ta[2] = {&a[0], &a[1]};
    gn_ttree_stats st[2];
    gn_err e = {0};
    for (int k = 0; k < 2; k++) {
        gn_ttree_init(&a[k], rank);
        gn_ttree_init(&b[k], rank);
    }
    CHECK_MSG(gn_ttree_build_parts(2, ta, parts, &src, o, st, 1, &e) == 0, "%s", e.msg);
    for (int k = 0; k < 2; k++) {
        gn_ttree_stats s1;
        CHECK_MSG(gn_ttree_build(&b[k], parts[k], &src, &o[k], &s1, &e) == 0, "%s", e.msg);
        CHECK_MSG(same_tree(&a[k], &b[k]), "rank %d part %d: side by side differs from alone", rank,
                  (int)parts[k]);
        CHECK(st[k].text_bytes == s1.text_bytes && st[k].nodes == s1.nodes);
        CHECK(st[k].text_bytes > 0 && (!bound || st[k].text_bytes <= bound));
        gn_ttree_free(&a[k]);
        gn_ttree_free(&b[k]);
    }
}

int main(void)
{
    pair(&TT_ISO, 3, GN_PART_RF, GN_PART_TF, 60000);
    pair(&TT_ANISO, 4, GN_PART_RF, GN_PART_RB, 0);

    /* errors: the second component's options are bad; n out of range */
    gn_walter m;
    CHECK(gn_walter_init(&m, &TT_ISO, NULL) == 0);
    gn_bsdf_src src;
    gn_walter_src(&m, &src);
    gn_ttree_opts o[2];
    gn_ttree_opts_default(&o[0]);
    gn_ttree_opts_default(&o[1]);
    o[0].rank = o[1].rank = 3;
    o[0].max_lg = 4;
    o[1].max_lg = 40;
    gn_ttree a[2];
    gn_ttree_init(&a[0], 3);
    gn_ttree_init(&a[1], 3);
    gn_ttree *ta[2] = {&a[0], &a[1]};
    gn_part parts[2] = {GN_PART_RF, GN_PART_TF};
    gn_err e = {0};
    int rc = gn_ttree_build_parts(2, ta, parts, &src, o, NULL, 1, &e);
    CHECK_MSG(rc == GN_ERANGE && strstr(e.msg, "max_lg") != NULL, "rc %d: %s", rc, e.msg);
    gn_err_clear(&e);
    CHECK(gn_ttree_build_parts(5, ta, parts, &src, o, NULL, 1, &e) == GN_EINVAL);
    gn_ttree_free(&a[0]);
    gn_ttree_free(&a[1]);
    return check_done("test_ttree_parts");
}
