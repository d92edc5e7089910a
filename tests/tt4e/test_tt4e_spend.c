/* test_tt4e_spend.c — how a size-bounded TT4 spends its bytes across incident cells
 * (ttree_build.c: TT4's incidence weights √(1/∫f²), between the per-incidence
 * 1/∫f² and the summed measure's 1). A byte-bounded TT4 of the exact anisotropic GGX
 * reflection (tests/ttree/tt_common.h parameters, 2 digits, the default log weight) is
 * scored on RADIANCE-style random incidences (48 θi uniform in solid angle to 77.5°, 1500
 * out directions each; truth from the long-double reference bsdf_ref.h, worse argument
 * order) against the figure the builder gave before the change (main at 8276932, the same
 * test compiled there): it must beat it by 2 % (after:
 * 0.3969; labelled heavy, ~30 s: the 2^7 refinement). The text fits the bound and uses 97 % of
 * it; the tree parses back to the same tree. */
#include "tt_common.h"
#include "tt_heldout.h"

#include <stdio.h>
#include <string.h>

/* The previous builder's error on this set (see the file comment). */
#define TT4_BEFORE 0.4174
/* The tree: max_lg 3, refined locally to 2^7, ≤ 200000 bytes (smaller depths are limited
 * by the sampling, not by where the bytes go: max_lg 4 deep 6 at 300 kB 0.6558 → 0.6521) */
#define TT4E_LG 3
#define TT4E_DEEP 7
#define TT4E_BOUND 200000

int main(void)
{
    gn_walter w;
    gn_bsdf_src src;
    gn_ttree_opts o;
    tt_setup(&TT_ANISO, 4, &w, &src, &o);
    o.max_lg = TT4E_LG;
    o.deep_lg = TT4E_DEEP;
    o.error_budget = 0.001; /* unreachable: the bound decides */
    o.max_bytes = TT4E_BOUND;
    o.digits = 2;
    gn_err e = {0};
    gn_ttree t;
    gn_ttree_init(&t, 4);
    gn_ttree_stats st;
    CHECK_MSG(gn_ttree_build(&t, GN_PART_RF, &src, &o, &st, &e) == 0, "%s", e.msg);
    size_t n = 0;
    char *s = gn_ttree_text(&t, &n);
    CHECK(s != NULL);
    size_t len = s ? strlen(s) : 0;
    CHECK(len == n && len == st.text_bytes);
    CHECK_MSG(len <= TT4E_BOUND && len >= 0.97 * TT4E_BOUND, "%zu bytes, bound %d", len,
              TT4E_BOUND);
    gn_ttree b;
    gn_ttree_init(&b, 4);
    CHECK_MSG(s && gn_ttree_parse(&b, 4, s, "tt4e", 1, &e) == 0, "%s", e.msg);
    CHECK(b.nnodes == t.nnodes && b.nval == t.nval);
    size_t same = 0;
    for (size_t k = 0; k < t.nval && k < b.nval; k++)
        same += memcmp(&b.val[k], &t.val[k], sizeof(float)) == 0;
    CHECK_MSG(same == t.nval, "%zu of %zu values read back bitwise", same, t.nval);
    for (size_t k = 0; k < t.nnodes && k < b.nnodes; k++)
        CHECK(t.kid[k] == b.kid[k] && t.lg[k] == b.lg[k] && t.off[k] == b.off[k]);
    free(s);
    gn_ttree_free(&b);
    tth_set h;
    CHECK(tth_make_n(&h, &TT_ANISO, GN_PART_RF, 48, 77.5, 1500, 0x48A77ull) == 0);
    double ra, rb;
    tth_score(&t, GN_PART_RF, &h, 90, &ra, &rb, NULL);
    double err = fmax(ra, rb);
    tth_set h2;
    CHECK(tth_make(&h2, &TT_ANISO, GN_PART_RF, 1500, 0x7744Dull) == 0);
    tth_score(&t, GN_PART_RF, &h2, 90, &ra, &rb, NULL);
    fprintf(stderr, "tt4 ≤ %d: %zu bytes, 48-set %.4f, 17-θi set %.4f\n", TT4E_BOUND, st.text_bytes,
            err, fmax(ra, rb));
    fprintf(stderr, "before: 48-set %.4f\n", TT4_BEFORE);
    CHECK_MSG(err <= 0.98 * TT4_BEFORE, "48-set held-out %.4f, before %.4f", err, TT4_BEFORE);
    tth_free(&h);
    tth_free(&h2);
    gn_ttree_free(&t);
    return check_done("test_tt4e_spend");
}
