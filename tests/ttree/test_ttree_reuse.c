/* test_ttree_reuse.c — the chooser reuses its sampling (master) tree, and a reciprocal
 * source is evaluated once per sample (gn_ttree_opts.src_reciprocal).
 *
 * Reuse: the chooser refines its master in place when it needs a finer one; the chosen
 * tree must equal, cell for cell and byte for byte of its text, a tree built directly with
 * the chosen depth, tolerance and sample tolerance (a master built at once, never refined).
 * Cases where the chooser did refine (sample tolerance below its first, 2 × the budget).
 *
 * src_reciprocal: the source here is symmetric by construction, s(i,o) = g(i,o) + g(o,i)
 * with g the anisotropic GGX model (IEEE addition commutes, so s(o,i) == s(i,o) bitwise).
 * Built with src_reciprocal = 0 the builder finds that by itself (its probe: 2048 pairs,
 * 4096 calls, stats.src_reciprocal) and gives the same tree as with src_reciprocal = 1,
 * with exactly 4096 more calls counted by the test's own wrapper; the stats' evals match
 * the wrapper's count; lookups are bitwise equal in both argument orders. The same source
 * skewed by 5 % between the orders is not taken for reciprocal: averaged, its build needs
 * more than 1.6 × the calls (each sample two). */
#include "tt_common.h"

#include <stdatomic.h>
#include <string.h>

typedef struct sym {
    const gn_bsdf_src *g;
    atomic_long calls;
    int skew; /* 1: × (1 + 0.05 (i_z − o_z)), no longer reciprocal */
} sym;

static double sym_eval(void *ctx, const double i[3], const double o[3])
{
    sym *s = ctx;
    atomic_fetch_add(&s->calls, 1);
    double f = s->g->eval(s->g->ctx, i, o) + s->g->eval(s->g->ctx, o, i);
    return s->skew ? f * (1 + 0.05 * (i[2] - o[2])) : f;
}

static int same_tree(const gn_ttree *a, const gn_ttree *b)
{
    if (a->rank != b->rank || a->nnodes != b->nnodes || a->nval != b->nval)
        return 0;
    for (size_t k = 0; k < a->nnodes; k++)
        if (a->kid[k] != b->kid[k] || a->lg[k] != b->lg[k] || a->off[k] != b->off[k])
            return 0;
    return memcmp(a->val, b->val, a->nval * sizeof *a->val) == 0;
}

static int same_text(const gn_ttree *a, const gn_ttree *b)
{
    size_t la = 0, lb = 0;
    char *ta = gn_ttree_text(a, &la), *tb = gn_ttree_text(b, &lb);
    int ok = ta && tb && la == lb && memcmp(ta, tb, la) == 0;
    free(ta);
    free(tb);
    return ok;
}

/* Choose to a budget, then rebuild directly with what was chosen. */
static void reuse_case(const char *name, const gn_bsdf_src *src, gn_part part, int rank,
                       int max_lg, int deep_lg, double budget, size_t max_bytes)
{
    gn_ttree_opts o;
    gn_ttree_opts_default(&o);
    o.rank = rank;
    o.nthreads = 2;
    o.max_lg = max_lg;
    o.deep_lg = deep_lg;
    o.error_budget = budget;
    o.max_bytes = max_bytes;
    gn_err e = { 0 };
    gn_ttree c, d;
    gn_ttree_init(&c, rank);
    gn_ttree_init(&d, rank);
    gn_ttree_stats sc, sd;
    CHECK_MSG(gn_ttree_build(&c, part, src, &o, &sc, &e) == 0, "%s", e.msg);
    o.tolerance = sc.tolerance;
    o.sample_tolerance = sc.sample_tolerance;
    o.max_bytes = 0;
    CHECK_MSG(gn_ttree_build(&d, part, src, &o, &sd, &e) == 0, "%s", e.msg);
    fprintf(stderr,
            "%s: chosen tol %.4g, sample tol %.4g (first %.4g), %zu bytes, %zu master nodes, "
            "%.2f s, %zu evals; direct: %zu bytes, %zu master nodes, %.2f s, %zu evals\n",
            name, sc.tolerance, sc.sample_tolerance, 2 * budget, sc.text_bytes,
            sc.master_nodes, sc.seconds, sc.evals, sd.text_bytes, sd.master_nodes,
            sd.seconds, sd.evals);
    CHECK(sc.sample_tolerance < 1.9 * budget); /* the chooser refined at least once */
    CHECK(same_tree(&c, &d));
    CHECK(same_text(&c, &d));
    /* the same master: as many nodes, so the direct build sampled what the refined one did */
    CHECK(sc.master_nodes == sd.master_nodes);
    CHECK(sc.max_lg == sd.max_lg);
    gn_ttree_free(&c);
    gn_ttree_free(&d);
}

int main(void)
{
    gn_walter wa, wi;
    CHECK(gn_walter_init(&wa, &TT_ANISO, NULL) == 0);
    CHECK(gn_walter_init(&wi, &TT_ISO, NULL) == 0);
    gn_bsdf_src sa, si;
    gn_walter_src(&wa, &sa);
    gn_walter_src(&wi, &si);

    /* ---- reuse: TT4 with deep refinement, TT4 under a size bound, TT3 */
    reuse_case("tt4 max_lg 3 deep 5", &sa, GN_PART_RF, 4, 3, 5, 0.5, 0);
    reuse_case("tt4 max_lg 3 deep 5 <= 40 kB", &sa, GN_PART_RF, 4, 3, 5, 0.3, 40000);
    reuse_case("tt3 max_lg 7", &si, GN_PART_TF, 3, 7, 0, 0.1, 0);

    /* ---- src_reciprocal */
    sym s = { .g = &sa };
    atomic_init(&s.calls, 0);
    gn_bsdf_src ss = { .ctx = &s, .eval = sym_eval };
    gn_ttree_opts o;
    gn_ttree_opts_default(&o);
    o.rank = 4;
    o.nthreads = 2;
    o.max_lg = 4;
    o.deep_lg = 5;
    o.tolerance = 0.2;
    gn_err e = { 0 };
    gn_ttree t0, t1;
    gn_ttree_init(&t0, 4);
    gn_ttree_init(&t1, 4);
    gn_ttree_stats s0, s1;
    CHECK_MSG(gn_ttree_build(&t0, GN_PART_RF, &ss, &o, &s0, &e) == 0, "%s", e.msg);
    long c0 = atomic_load(&s.calls);
    atomic_store(&s.calls, 0);
    o.src_reciprocal = 1;
    CHECK_MSG(gn_ttree_build(&t1, GN_PART_RF, &ss, &o, &s1, &e) == 0, "%s", e.msg);
    long c1 = atomic_load(&s.calls);
    fprintf(stderr, "src_reciprocal: %ld calls (averaging: %ld), stats %zu / %zu, %zu bytes\n",
            c1, c0, s1.evals, s0.evals, s1.text_bytes);
    CHECK(s0.evals == (size_t)c0 && s1.evals == (size_t)c1);
    CHECK(same_tree(&t0, &t1));
    CHECK(s0.src_reciprocal == 1 && s1.src_reciprocal == 1);
    CHECK(c0 == c1 + 4096); /* the probe's 2048 pairs, both orders */
    /* skewed: not reciprocal, so averaged (c = X + 2·S against X + S, S dominating) */
    s.skew = 1;
    atomic_store(&s.calls, 0);
    o.src_reciprocal = 0;
    gn_ttree t2;
    gn_ttree_init(&t2, 4);
    gn_ttree_stats s2;
    CHECK_MSG(gn_ttree_build(&t2, GN_PART_RF, &ss, &o, &s2, &e) == 0, "%s", e.msg);
    long c2 = atomic_load(&s.calls);
    fprintf(stderr, "skewed source: %ld calls, src_reciprocal %d\n", c2, s2.src_reciprocal);
    CHECK(s2.src_reciprocal == 0);
    CHECK(s2.evals == (size_t)c2);
    CHECK(c2 > 1.6 * (double)c1);
    gn_ttree_free(&t2);
    long same = 0, n = 100000;
    uint64_t r = 0x5EC1ull;
    for (long k = 0; k < n; k++) {
        double i[3], out[3], pa[4], pb[4];
        double *v[2] = { i, out };
        for (int j = 0; j < 2; j++) {
            r = r * 6364136223846793005ull + 1442695040888963407ull;
            double z = (double)(r >> 11) / 9007199254740992.0;
            r = r * 6364136223846793005ull + 1442695040888963407ull;
            double ph = 2 * M_PI * (double)(r >> 11) / 9007199254740992.0, rr = sqrt(1 - z * z);
            v[j][0] = rr * cos(ph), v[j][1] = rr * sin(ph), v[j][2] = z;
        }
        gn_ttree_pos(4, i, out, pa);
        gn_ttree_pos(4, out, i, pb);
        same += gn_ttree_lookup(&t1, pa) == gn_ttree_lookup(&t1, pb);
    }
    CHECK(same == n);
    gn_ttree_free(&t0);
    gn_ttree_free(&t1);
    return check_done("test_ttree_reuse");
}
