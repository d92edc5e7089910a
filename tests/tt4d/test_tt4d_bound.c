/* test_tt4d_bound.c — the value precision (gn_ttree_opts.digits: TT4 2, TT3 3, asked for;
 * the defaults stay 3 and 4) and
 * the size-bound search buy accuracy at a fixed byte bound. Two byte-bounded trees of the
 * exact models (tests/ttree/tt_common.h parameters): TT4 of the anisotropic GGX reflection
 * (max_lg 4, deep 6, ≤ 150000 bytes) and TT3 of walter-iso transmission (max_lg 7, ≤ 40000
 * bytes). Each: the text (strlen of gn_ttree_text) fits the bound,
 * uses at least 97 % of it and equals the builder's byte count; parsed back with
 * gn_ttree_parse it gives the same tree, every value bitwise; every value is the strtof of
 * its own snprintf "%.{d}g" (d = the digits kept: the builder kept that rounding, so the
 * text, which prints "%.4g", loses nothing); its held-out error (tests/ttree/tt_heldout.h,
 * truth from the long-double reference bsdf_ref.h, worse argument order) against the figure
 * the previous builder (main at 1a24f87: TT4 3 digits, TT3 4, a size search that stopped
 * at 95 % of the bound) gave on the same set: TT3 beats it by 2.5 %; TT4 at this small size
 * is limited by the sampling depth, not the bytes (0.5554 before), and must be no worse
 * (its gain shows at 3 MB, bench_ttree row 12 vs 16). Those figures were measured with
 * this test compiled against that tree (-DTT4D_HEAD: digits 4 for the rounding check);
 * there the TT3 rounding check fails too (36 of 5678 values, the normal-incidence means of
 * tt_centre_even, were held unrounded, so the tree read back differed from the built). */
#include "tt_common.h"
#include "tt_heldout.h"

#include <stdio.h>
#include <string.h>

/* Previous builder's held-out errors on these sets (see the file comment). */
#define TT4_BEFORE 0.5554
#define TT3_BEFORE 0.1549

static double score(const gn_ttree *t, gn_part part, const tth_set *h)
{
    double ra, rb;
    tth_score(t, part, h, 90, &ra, &rb, NULL);
    return fmax(ra, rb);
}

/* Build under bound with the defaults; check text, parse-back and rounding; returns the
 * held-out error. */
static double bounded(const char *name, const gn_walter_params *p, gn_part part, int rank,
                      int max_lg, int deep_lg, size_t bound, int digits, const tth_set *h)
{
    gn_walter w;
    CHECK(gn_walter_init(&w, p, NULL) == 0);
    gn_bsdf_src src;
    gn_walter_src(&w, &src);
    gn_ttree_opts o;
    gn_ttree_opts_default(&o);
    o.rank = rank;
    o.nthreads = 2;
    o.max_lg = max_lg;
    o.deep_lg = deep_lg;
    o.error_budget = 0.001; /* unreachable: the bound decides */
    o.max_bytes = bound;
#ifndef TT4D_HEAD
    o.digits = digits;
    o.log_weight = 0; /* the digits alone, as the "before" figures were measured (no log term) */
#endif
    gn_err e = { 0 };
    gn_ttree t;
    gn_ttree_init(&t, rank);
    gn_ttree_stats st;
    CHECK_MSG(gn_ttree_build(&t, part, &src, &o, &st, &e) == 0, "%s", e.msg);
    size_t n = 0;
    char *s = gn_ttree_text(&t, &n);
    CHECK(s != NULL);
    size_t len = s ? strlen(s) : 0;
    CHECK(len == n && len == st.text_bytes);
    CHECK_MSG(len <= bound && len >= 0.97 * (double)bound, "%s: %zu bytes, bound %zu", name, len,
              bound);
    gn_ttree b;
    gn_ttree_init(&b, rank);
    CHECK_MSG(s && gn_ttree_parse(&b, rank, s, name, 1, &e) == 0, "%s", e.msg);
    CHECK(b.nnodes == t.nnodes && b.nval == t.nval);
    size_t same = 0, kept = 0;
    for (size_t k = 0; k < t.nval && k < b.nval; k++) {
        same += memcmp(&b.val[k], &t.val[k], sizeof(float)) == 0;
        char buf[32];
        snprintf(buf, sizeof buf, "%.*g", digits, (double)t.val[k]);
        kept += strtof(buf, NULL) == t.val[k];
    }
    CHECK_MSG(same == t.nval, "%s: %zu of %zu values read back bitwise", name, same, t.nval);
    CHECK_MSG(kept == t.nval, "%s: %zu of %zu values at %d digits", name, kept, t.nval, digits);
    for (size_t k = 0; k < t.nnodes && k < b.nnodes; k++)
        CHECK(t.kid[k] == b.kid[k] && t.lg[k] == b.lg[k] && t.off[k] == b.off[k]);
    double err = score(&t, part, h);
    fprintf(stderr, "%s ≤ %zu: %zu bytes, %zu values, held-out %.4f\n", name, bound, len,
            t.nval, err);
    free(s);
    gn_ttree_free(&b);
    gn_ttree_free(&t);
    return err;
}

int main(void)
{
    tth_set h4, h3;
    CHECK(tth_make(&h4, &TT_ANISO, GN_PART_RF, 1500, 0x7744Dull) == 0);
    CHECK(tth_make(&h3, &TT_ISO, GN_PART_TF, 1500, 0x7733Dull) == 0);
#ifdef TT4D_HEAD
    int d4 = 4, d3 = 4; /* the previous builder: TT4 kept 3 digits, some leaves 2 */
#else
    int d4 = 2, d3 = 3;
#endif
    double e4 = bounded("tt4 max_lg 4 deep 6", &TT_ANISO, GN_PART_RF, 4, 4, 6, 150000, d4, &h4);
    double e3 = bounded("tt3 tf max_lg 7", &TT_ISO, GN_PART_TF, 3, 7, 0, 40000, d3, &h3);
    fprintf(stderr, "before: tt4 %.4f, tt3 %.4f\n", TT4_BEFORE, TT3_BEFORE);
    CHECK_MSG(e4 <= 1.002 * TT4_BEFORE, "tt4 held-out %.4f, before %.4f", e4, TT4_BEFORE);
    CHECK_MSG(e3 <= 0.975 * TT3_BEFORE, "tt3 held-out %.4f, before %.4f", e3, TT3_BEFORE);
    tth_free(&h4);
    tth_free(&h3);
    return check_done("test_tt4d_bound");
}
