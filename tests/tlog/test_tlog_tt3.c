/* test_tlog_tt3.c — a TT3 transmission tree of the exact walter-iso model (α_t 0.15, η 1.5:
 * exactly 0 outside the BTDF's cone) under a byte bound keeps its zeros and tails: the log
 * RMS √(mean ln²((t + 10⁻³)/(f + 10⁻³))) (post/heldout.c's form) over the held-out pairs of
 * tt_heldout.h (17 incidences, half uniform, half near the refracted direction; truth from
 * the long-double textbook reference bsdf_ref.h) stays below a bound that the builder
 * without the log error (opts.log_weight 0: squared absolute errors only, where a tail of
 * 10⁻³ beside a peak of several sr⁻¹ costs nothing) exceeds; the relative RMS stays close.
 * The share of held-out pairs with f = 0 is counted from the reference itself. */
#include "tt_common.h"
#include "tt_heldout.h"

#define BYTES 100000
#define LOG_BOUND 0.6  /* log_weight 0: 1.045; default 0.05: 0.419 */
#define REL_BOUND 0.16 /* log_weight 0: 0.145; default: 0.149 */

/* Log RMS and relative RMS of t over h in the forward order. */
static void score(const gn_ttree *t, const tth_set *h, double *lrms, double *rel)
{
    double l2 = 0, e2 = 0, f2 = 0;
    for (int k = 0; k < h->n; k++) {
        double v = tth_query(t, GN_PART_TF, h->i[k], h->o[k]), f = h->f[k];
        double l = log((v + 1e-3) / (f + 1e-3));
        l2 += l * l;
        e2 += (v - f) * (v - f);
        f2 += f * f;
    }
    *lrms = sqrt(l2 / h->n);
    *rel = sqrt(e2 / f2);
}

/* Build the tree with log_weight lw, score it; 0 or −1. */
static int run(const gn_bsdf_src *src, double lw, const tth_set *h, double *lrms, double *rel)
{
    gn_ttree_opts o;
    gn_ttree_opts_default(&o);
    o.rank = 3;
    o.nthreads = 2;
    o.max_bytes = BYTES;
    if (lw >= 0)
        o.log_weight = lw;
    gn_ttree t;
    gn_ttree_init(&t, 3);
    gn_ttree_stats st;
    gn_err e = {0};
    int rc = gn_ttree_build(&t, GN_PART_TF, src, &o, &st, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return -1;
    CHECK_MSG(gn_ttree_text_bytes(&t) <= BYTES, "%zu bytes", gn_ttree_text_bytes(&t));
    score(&t, h, lrms, rel);
    fprintf(stderr, "tf TT3 log_weight %g: %zu B, %zu leaves, log RMS %.4f, rel RMS %.4f\n",
            o.log_weight, gn_ttree_text_bytes(&t), st.leaves, *lrms, *rel);
    gn_ttree_free(&t);
    return 0;
}

int main(void)
{
    gn_walter w;
    CHECK(gn_walter_init(&w, &TT_ISO, NULL) == 0);
    gn_bsdf_src src;
    gn_walter_src(&w, &src);
    tth_set h;
    CHECK(tth_make(&h, &TT_ISO, GN_PART_TF, 200, 0x71095eedull) == 0);
    int zeros = 0;
    for (int k = 0; k < h.n; k++)
        zeros += h.f[k] == 0;
    fprintf(stderr, "%d of %d held-out pairs have f = 0\n", zeros, h.n);
    CHECK_MSG(zeros > h.n / 5, "only %d zeros: not the case under test", zeros);

    double l0, r0, l1, r1;
    if (run(&src, 0, &h, &l0, &r0) == 0 && run(&src, -1, &h, &l1, &r1) == 0) {
        CHECK_MSG(l1 <= LOG_BOUND, "log RMS %.4f > %.2f", l1, LOG_BOUND);
        CHECK_MSG(l0 > LOG_BOUND, "without the log error %.4f ≤ %.2f: the bound tests nothing", l0,
                  LOG_BOUND);
        CHECK_MSG(r1 <= REL_BOUND, "rel RMS %.4f > %.2f", r1, REL_BOUND);
    }
    tth_free(&h);
    return check_done("test_tlog_tt3");
}
