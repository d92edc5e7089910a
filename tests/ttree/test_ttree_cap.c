/* test_ttree_cap.c — the size-bound search (ttree_build.c cap_tolerance: a bracket from a
 * nearby tolerance, closed by regula falsi) chooses well. For TT4 (anisotropic GGX, max_lg
 * 3, deep 5) and TT3 (walter-iso transmission, max_lg 7) under bounds the budget cannot
 * meet: the chosen tree's text, printed and measured here (strlen of gn_ttree_text), fits
 * the bound and uses at least 90 % of it; a tighter bound never scores better on an
 * independent held-out set (tests/ttree/tt_heldout.h: the long-double reference model,
 * not the builder's pairs); and no fixed-tolerance tree built on the same sampling (the
 * chosen sample tolerance, 7 tolerances spread ×1.5 apart around the chosen one) that
 * also fits the bound scores more than 3 % better on that set. */
#include "tt_common.h"
#include "tt_heldout.h"

#include <string.h>

static size_t text_len(const gn_ttree *t)
{
    size_t n = 0;
    char *s = gn_ttree_text(t, &n);
    size_t l = s ? strlen(s) : 0;
    free(s);
    CHECK(l == n);
    return l;
}

static double score(const gn_ttree *t, gn_part part, const tth_set *h)
{
    double ra, rb;
    tth_score(t, part, h, 90, &ra, &rb, NULL);
    return fmax(ra, rb);
}

/* Build under bound; returns the held-out error; *tol, *stol the chosen tolerances. */
static double capped(const char *name, const gn_bsdf_src *src, gn_part part, int rank, int max_lg,
                     int deep_lg, size_t bound, const tth_set *h, double *tol, double *stol)
{
    gn_ttree_opts o;
    gn_ttree_opts_default(&o);
    o.rank = rank;
    o.nthreads = 2;
    o.max_lg = max_lg;
    o.deep_lg = deep_lg;
    o.error_budget = 0.001; /* unreachable: the bound decides */
    o.max_bytes = bound;
    gn_err e = {0};
    gn_ttree t;
    gn_ttree_init(&t, rank);
    gn_ttree_stats st;
    CHECK_MSG(gn_ttree_build(&t, part, src, &o, &st, &e) == 0, "%s", e.msg);
    size_t len = text_len(&t);
    double err = score(&t, part, h);
    fprintf(stderr,
            "%s ≤ %zu: %zu bytes (stats %zu), tol %.4g, sample tol %.4g, held-out %.4f, "
            "%d prunes\n",
            name, bound, len, st.text_bytes, st.tolerance, st.sample_tolerance, err, st.prunes);
    CHECK(len == st.text_bytes);
    CHECK(len <= bound);
    CHECK(len >= 0.9 * (double)bound);
    *tol = st.tolerance;
    *stol = st.sample_tolerance;
    gn_ttree_free(&t);
    return err;
}

/* The best held-out error of fixed-tolerance trees on the same sampling that fit bound. */
static double best_fixed(const gn_bsdf_src *src, gn_part part, int rank, int max_lg, int deep_lg,
                         size_t bound, double tol, double stol, const tth_set *h)
{
    double best = INFINITY;
    for (int k = -3; k <= 3; k++) {
        gn_ttree_opts o;
        gn_ttree_opts_default(&o);
        o.rank = rank;
        o.nthreads = 2;
        o.max_lg = max_lg;
        o.deep_lg = deep_lg;
        o.tolerance = tol * pow(1.5, k);
        o.sample_tolerance = stol;
        gn_err e = {0};
        gn_ttree t;
        gn_ttree_init(&t, rank);
        CHECK_MSG(gn_ttree_build(&t, part, src, &o, NULL, &e) == 0, "%s", e.msg);
        if (text_len(&t) <= bound)
            best = fmin(best, score(&t, part, h));
        gn_ttree_free(&t);
    }
    return best;
}

static void cases(const char *name, const gn_walter_params *p, gn_part part, int rank, int max_lg,
                  int deep_lg, size_t loose, size_t tight)
{
    gn_walter w;
    CHECK(gn_walter_init(&w, p, NULL) == 0);
    gn_bsdf_src src;
    gn_walter_src(&w, &src);
    tth_set h;
    CHECK(tth_make(&h, p, part, 1500, 0xCA9ull + (uint64_t)rank) == 0);
    double tl, sl, tt, stt;
    double el = capped(name, &src, part, rank, max_lg, deep_lg, loose, &h, &tl, &sl);
    double et = capped(name, &src, part, rank, max_lg, deep_lg, tight, &h, &tt, &stt);
    CHECK(et >= el); /* less room, no better */
    double bf = best_fixed(&src, part, rank, max_lg, deep_lg, loose, tl, sl, &h);
    fprintf(stderr, "%s: best fixed-tolerance tree within %zu: held-out %.4f (chosen %.4f)\n", name,
            loose, bf, el);
    CHECK(isfinite(bf));
    CHECK(el <= 1.03 * bf);
    tth_free(&h);
}

int main(void)
{
    cases("tt4 max_lg 3 deep 5", &TT_ANISO, GN_PART_RF, 4, 3, 5, 60000, 30000);
    cases("tt3 max_lg 7", &TT_ISO, GN_PART_TF, 3, 7, 0, 80000, 40000);
    return check_done("test_ttree_cap");
}
