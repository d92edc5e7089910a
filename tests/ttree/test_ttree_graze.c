/* test_ttree_graze.c — a TT3 reflection tree under a size bound keeps its grazing columns:
 * the exact walter-iso model (a narrow lobe whose peak value grows steeply toward grazing
 * and moves with θi) built by gn_ttree_build to RADIANCE's -g 6 size for one part
 * (440 kB), judged on RADIANCE-style held-out pairs (tt_heldout.h) against the long-double
 * textbook model bsdf_ref.h: the summed relative RMS √(Σ(t−f)²/Σf²) over the grazing
 * incidences θi 62.5°…82.5° in both argument orders, and over all 17 incidences, are
 * bounded (0.045); and at the peak of θi 73°…77° (out 0°…3° beyond the mirror direction)
 * the tree's relative RMS against the reference is bounded (0.04): a column merged in θi
 * holds one mean of a peak that grows steeply across it. Before the bound softened the
 * per-incidence weights (ttree_build.c) these were 0.047 / 0.049 and 0.057; after,
 * 0.043 / 0.043 and 0.034. */
#include "tt_common.h"
#include "tt_heldout.h"

/* Relative RMS of the tree over the pairs of h with θi in [lo, hi], both orders. */
static void score_band(const gn_ttree *t, const tth_set *h, double lo, double hi, double *ra,
                       double *rb)
{
    double ea = 0, eb = 0, fa = 0, fb = 0;
    for (int k = 0; k < h->n; k++) {
        if (h->thi[k] < lo || h->thi[k] > hi)
            continue;
        double ta = tth_query(t, GN_PART_RF, h->i[k], h->o[k]);
        double tb = tth_query(t, GN_PART_RF, h->o[k], h->i[k]);
        ea += (ta - h->f[k]) * (ta - h->f[k]);
        eb += (tb - h->fb[k]) * (tb - h->fb[k]);
        fa += h->f[k] * h->f[k];
        fb += h->fb[k] * h->fb[k];
    }
    *ra = fa > 0 ? sqrt(ea / fa) : 0;
    *rb = fb > 0 ? sqrt(eb / fb) : 0;
}

int main(void)
{
    gn_walter w;
    CHECK(gn_walter_init(&w, &TT_ISO, NULL) == 0);
    gn_bsdf_src src;
    gn_walter_src(&w, &src);
    gn_ttree_opts o;
    gn_ttree_opts_default(&o);
    o.rank = 3;
    o.nthreads = 2;
    o.max_bytes = 440000;
    gn_ttree t;
    gn_ttree_init(&t, 3);
    gn_ttree_stats st;
    gn_err e = { 0 };
    int rc = gn_ttree_build(&t, GN_PART_RF, &src, &o, &st, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return check_done("test_ttree_graze");
    CHECK_MSG(gn_ttree_text_bytes(&t) <= 440000, "%zu bytes", gn_ttree_text_bytes(&t));

    tth_set h;
    CHECK(tth_make(&h, &TT_ISO, GN_PART_RF, 2000, 0x6EA2Eull) == 0);
    double ga, gb, aa, ab;
    score_band(&t, &h, 62, 83, &ga, &gb);
    score_band(&t, &h, 0, 90, &aa, &ab);
    fprintf(stderr, "TT3 rf ≤ 440 kB: %zu bytes; held-out rel RMS θi 62.5–82.5: %.4f / %.4f, "
                    "all θi: %.4f / %.4f (orders)\n",
            gn_ttree_text_bytes(&t), ga, gb, aa, ab);
    CHECK_MSG(ga <= 0.045 && gb <= 0.045, "grazing %.4f / %.4f", ga, gb);
    CHECK_MSG(aa <= 0.045 && ab <= 0.045, "all %.4f / %.4f", aa, ab);

    /* the peak at θi 73°…77°: out 0°…3° beyond the mirror direction (toward grazing, where
     * the lobe's maximum lies), the tree's relative RMS against the reference, every 0.25° of θi */
    const double deg = M_PI / 180;
    double e2 = 0, f2 = 0;
    for (int k = 0; k <= 16; k++)
        for (int d = 0; d <= 3; d++) {
            double th = (73 + 0.25 * k) * deg, tho = th + d * deg;
            double i[3] = { sin(th), 0, cos(th) }, out[3] = { -sin(tho), 0, cos(tho) };
            double f = (double)ref_f(&TT_ISO, i, out), v = tth_query(&t, GN_PART_RF, i, out);
            e2 += (v - f) * (v - f);
            f2 += f * f;
        }
    double track = sqrt(e2 / f2);
    fprintf(stderr, "peak track θi 73–77°: relative RMS %.4f\n", track);
    CHECK_MSG(track <= 0.04, "peak track %.4f", track);
    tth_free(&h);
    gn_ttree_free(&t);
    return check_done("test_ttree_graze");
}
