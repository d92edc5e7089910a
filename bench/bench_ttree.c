/* bench_ttree.c — tensor-tree builder figures: TT3 of the exact walter-iso model (rf + tf)
 * with the depth and tolerance chosen (default budget, and limited to RADIANCE's -g 6
 * size), with max_lg fixed at 5…8 (tolerance chosen) and uniform (tolerance 0); TT4 of the
 * anisotropic GGX reflection at max_lg 5 and 6, and at max_lg 5 refined locally to 2^8
 * where the lobe is (deep_lg 8: to a size bound, or at a fixed tolerance). Per row: text
 * bytes, wall seconds, peak RSS of a child process that does only that build, held-out
 * relative RMS (worse argument order) against the long-double reference on RADIANCE-style
 * held-out pairs (tests/ttree/tt_heldout.h), the RMS reciprocity gap of R on those pairs
 * √(Σ(f(i,o)−f(o,i))²/Σ mean²), the builder's own estimate and its largest relative gap
 * (TT4 rows also the child's CPU seconds: wall time on a shared machine overstates).
 * Below each row, per part: source evaluations and the builder's seconds per phase.
 * Row 12 keeps 2 digits (gn_ttree_opts.digits), row 16 is it at the default 3; row 17 is
 * row 1 at 3 digits. TT4 errors print to 4 digits (row 12's target, issue 10 §5: ≤ 0.2195).
 * Usage: bench_ttree [quick | tt4 | deep | tt3 | row N] (deep: only the deep_lg TT4 rows;
 * tt3: the two TT3 auto rows; row N: row N of the full list in this process, for perf). */
#include "bsdf.h"
#include "tt_heldout.h"
#include "ttree_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const gn_walter_params ISO = { .model = GN_MODEL_WALTER, .kd = 0.02, .ksr = 0.9,
                                      .f0r = 0.04, .alpha_r = 0.08, .alpha_rx = 0.08,
                                      .alpha_ry = 0.08, .kst = 0.85, .f0t = 0.04,
                                      .alpha_t = 0.15, .eta_i = 1, .eta_o = 1.5, .kdt = 0 };
static const gn_walter_params ANISO = { .model = GN_MODEL_ANISO, .kd = 0.02, .ksr = 0.9,
                                        .f0r = 0.04, .alpha_r = 0.08, .alpha_rx = 0.05,
                                        .alpha_ry = 0.2, .kst = 0.85, .f0t = 0.04,
                                        .alpha_t = 0.15, .eta_i = 1, .eta_o = 1.5, .kdt = 0 };

typedef struct row {
    const char *name;
    int rank, max_lg;
    double tol;
    size_t max_bytes; /* per part */
    int deep_lg;      /* local refinement beyond max_lg (gn_ttree_opts.deep_lg; 0: none) */
    int digits;       /* gn_ttree_opts.digits (0: the default) */
} row;

/* Build the parts of one row (in this process), print one line. */
static int run_row(const row *r)
{
    const gn_walter_params *p = r->rank == 3 ? &ISO : &ANISO;
    gn_walter w;
    gn_err e = { 0 };
    if (gn_walter_init(&w, p, &e))
        return 1;
    gn_bsdf_src src;
    gn_walter_src(&w, &src);
    gn_part parts[2] = { GN_PART_RF, GN_PART_TF };
    int np = r->rank == 3 ? 2 : 1;
    double secs = 0, est = 0, gap = 0, err[2] = { 0, 0 }, err775 = 0, rgap = 0;
    size_t bytes = 0, evals = 0;
    int depth = 0;
    gn_ttree_stats ps[2];
    double cpu[2] = { 0, 0 };
    memset(ps, 0, sizeof ps);
    for (int k = 0; k < np; k++) {
        gn_ttree_opts o;
        gn_ttree_opts_default(&o);
        o.rank = r->rank;
        o.max_lg = r->max_lg;
        o.tolerance = r->tol;
        o.max_bytes = r->max_bytes;
        o.deep_lg = r->deep_lg;
        o.nthreads = 2;
        o.digits = r->digits;
        gn_ttree t;
        gn_ttree_init(&t, r->rank);
        gn_ttree_stats st;
        clock_t c0 = clock();
        if (gn_ttree_build(&t, parts[k], &src, &o, &st, &e)) {
            fprintf(stderr, "bench_ttree: %s\n", e.msg);
            return 1;
        }
        secs += st.seconds;
        bytes += st.text_bytes;
        evals += st.evals;
        ps[k] = st;
        cpu[k] = (double)(clock() - c0) / CLOCKS_PER_SEC; /* the builder's, both threads */
        est = fmax(est, st.est_rel_rms);
        gap = fmax(gap, st.recip_gap);
        depth = st.max_lg > depth ? st.max_lg : depth;
        tth_set h;
        if (tth_make(&h, p, parts[k], 4000, 0xBE4C40ull + (uint64_t)k))
            return 1;
        double ra, rb;
        tth_score(&t, parts[k], &h, 90, &ra, &rb, k == 0 ? &rgap : NULL);
        err[k] = fmax(ra, rb);
        tth_free(&h);
        if (r->rank == 4) { /* RADIANCE's anisotropic set: 48 random θi ≤ 77.5°, 1500 each */
            if (tth_make_n(&h, p, parts[k], 48, 77.5, 1500, 0x48A77ull))
                return 1;
            tth_score(&t, parts[k], &h, 90, &ra, &rb, NULL);
            err775 = fmax(ra, rb);
            tth_free(&h);
        }
        gn_ttree_free(&t);
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    if (r->rank == 3)
        printf("%-28s %9.3f MB %7.2f s %6ld MB  depth %2d  R %.3f  T %.3f  R gap rms %.3f  (est "
               "%.3f, gap max %.2f)\n",
               r->name, bytes / 1e6, secs, ru.ru_maxrss / 1024, depth, err[0], err[1], rgap, est,
               gap);
    else
        printf("%-28s %9.3f MB %7.2f s %6ld MB  depth %2d  R %.4f  (48 random θi ≤ 77.5: %.4f)  "
               "(est %.3f, gap %.2g, cpu %.1f s)\n",
               r->name, bytes / 1e6, secs, ru.ru_maxrss / 1024, depth, err[0], err775, est, gap,
               (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
                   (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec);
    for (int k = 0; k < np; k++) /* where the builder's time went */
        printf("    %s: builder cpu %.2f s, %.3g evals; wall s: pre %.2f holdout %.2f master %.2f refine %.2f (%d) choose "
               "%.2f (%d prunes, %d scores) pack %.2f score %.2f; master %zu nodes%s; tol %.4g sample tol %.4g; %zu leaves %zu values\n",
               k ? "tf" : "rf", cpu[k], (double)ps[k].evals, ps[k].t_pre, ps[k].t_holdout,
               ps[k].t_master, ps[k].t_refine, ps[k].refines, ps[k].t_choose, ps[k].prunes,
               ps[k].scores, ps[k].t_pack, ps[k].t_score, ps[k].master_nodes,
               ps[k].src_reciprocal ? "; one eval a sample (reciprocal source)" : "",
               ps[k].tolerance, ps[k].sample_tolerance, ps[k].leaves, ps[k].values);
    (void)evals;
    fflush(stdout);
    return 0;
}

/* RADIANCE's sampling without its reduction, as a reference on the same held-out pairs:
 * a uniform grid of side 2^K holding the model at each cell centre (TT3: the lower half of
 * dimension 0, the upper half "{ 0 }"). */
static int centre_grid(gn_ttree *t, const gn_walter *w, int rank, int K, gn_part part)
{
    double zi = (part == GN_PART_RF || part == GN_PART_TF) ? 1 : -1;
    double zo = (part == GN_PART_RF || part == GN_PART_TB) ? 1 : -1;
    size_t root, kids, v0, N = (size_t)1 << K;
    gn_ttree_init(t, rank);
    if (gn_tt_add_nodes(t, 1, &root))
        return -1;
    int lg = rank == 3 ? K - 1 : K; /* TT3: each child grid covers half of every dimension */
    size_t side = (size_t)1 << lg, n = 1;
    for (int d = 0; d < rank; d++)
        n *= side;
    int nkids = rank == 3 ? 8 : 1;
    if (rank == 3) {
        if (gn_tt_add_nodes(t, 8, &kids))
            return -1;
        t->kid[root] = (int32_t)kids;
    } else {
        kids = root;
    }
    for (int c = 0; c < nkids; c++) {
        size_t node = kids + (size_t)c;
        if (rank == 3 && (c & 1)) { /* upper half of dimension 0 */
            if (gn_tt_add_values(t, 1, &v0))
                return -1;
            t->off[node] = v0;
            continue;
        }
        if (gn_tt_add_values(t, n, &v0))
            return -1;
        t->lg[node] = (uint8_t)lg;
        t->off[node] = v0;
        double org[4] = { 0, 0, 0, 0 };
        for (int d = 0; d < rank && rank == 3; d++)
            org[d] = ((c >> d) & 1) * 0.5;
        for (size_t k = 0; k < n; k++) {
            double x[4];
            size_t r = k;
            for (int d = rank - 1; d >= 0; d--) {
                x[d] = org[d] + ((double)(r % side) + 0.5) / (double)N;
                r /= side;
            }
            double i[3], o[3], d2[2];
            if (rank == 3) {
                double sn = 1 - 2e-6 - 2 * x[0];
                sn = sn < 0 ? 0 : sn > 1 ? 1 : sn;
                i[0] = -sn, i[1] = 0, i[2] = zi * sqrt(1 - sn * sn);
            } else {
                gn_sc_square_to_disk(x[0], x[1], d2);
                i[0] = -d2[0], i[1] = -d2[1];
                i[2] = zi * sqrt(fmax(0, 1 - d2[0] * d2[0] - d2[1] * d2[1]));
            }
            gn_sc_square_to_disk(x[rank - 2], x[rank - 1], d2);
            o[0] = d2[0], o[1] = d2[1], o[2] = zo * sqrt(fmax(0, 1 - d2[0] * d2[0] - d2[1] * d2[1]));
            t->val[v0 + k] = (float)gn_walter_value(w, i, o);
        }
    }
    return 0;
}

static int run_centre(int rank, int K)
{
    const gn_walter_params *p = rank == 3 ? &ISO : &ANISO;
    gn_walter w;
    if (gn_walter_init(&w, p, NULL))
        return 1;
    gn_part parts[2] = { GN_PART_RF, GN_PART_TF };
    double err[2] = { 0, 0 }, e775 = 0;
    size_t bytes = 0;
    for (int k = 0; k < (rank == 3 ? 2 : 1); k++) {
        gn_ttree t;
        if (centre_grid(&t, &w, rank, K, parts[k]))
            return 1;
        bytes += gn_ttree_text_bytes(&t);
        tth_set h;
        double ra, rb;
        if (tth_make(&h, p, parts[k], 4000, 0xBE4C40ull + (uint64_t)k))
            return 1;
        tth_score(&t, parts[k], &h, 90, &ra, &rb, NULL);
        err[k] = fmax(ra, rb);
        tth_free(&h);
        if (rank == 4) {
            if (tth_make_n(&h, p, parts[k], 48, 77.5, 1500, 0x48A77ull))
                return 1;
            tth_score(&t, parts[k], &h, 90, &ra, &rb, NULL);
            e775 = fmax(ra, rb);
            tth_free(&h);
        }
        gn_ttree_free(&t);
    }
    if (rank == 3)
        printf("centre-sampled uniform 2^%d    %9.3f MB  (RADIANCE-style, unreduced)  R %.3f  T "
               "%.3f\n",
               K, bytes / 1e6, err[0], err[1]);
    else
        printf("centre-sampled uniform 2^%d    %9.3f MB  (RADIANCE-style, unreduced)  R %.3f  "
               "(48 random θi ≤ 77.5: %.3f)\n",
               K, bytes / 1e6, err[0], e775);
    fflush(stdout);
    return 0;
}

/* Each row in its own child process, so that its peak RSS is its own. */
static int run(const row *r)
{
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0)
        return run_row(r);
    if (pid == 0)
        _exit(run_row(r));
    int status = 0;
    if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status))
        return 1;
    return WEXITSTATUS(status);
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "quick") == 0;
    int only4 = argc > 1 && strcmp(argv[1], "tt4") == 0;
    int deep = argc > 1 && strcmp(argv[1], "deep") == 0; /* only the deep TT4 rows */
    only4 |= deep;
    int tt3 = argc > 1 && strcmp(argv[1], "tt3") == 0; /* only the two TT3 auto rows */
    int one = argc > 2 && strcmp(argv[1], "row") == 0 ? atoi(argv[2]) : -1; /* in-process */
    static const row quick_rows[] = { { "TT3 uniform max_lg 4", 3, 4, 0, 0, 0, 0 } };
    static const row rows[] = {
        { "TT3 auto (budget 0.05)", 3, 0, -1, 0, 0, 0 },
        { "TT3 auto, ≤ 0.89 MB (R+T)", 3, 0, -1, 445000, 0, 0 },
        { "TT3 max_lg 5, tol chosen", 3, 5, -1, 0, 0, 0 },
        { "TT3 max_lg 6, tol chosen", 3, 6, -1, 0, 0, 0 },
        { "TT3 max_lg 7, tol chosen", 3, 7, -1, 0, 0, 0 },
        { "TT3 max_lg 8, tol chosen", 3, 8, -1, 0, 0, 0 },
        { "TT3 uniform max_lg 5", 3, 5, 0, 0, 0, 0 },
        { "TT3 uniform max_lg 6", 3, 6, 0, 0, 0, 0 },
        { "TT3 uniform max_lg 7", 3, 7, 0, 0, 0, 0 },
        { "TT4 aniso max_lg 5, tol chosen", 4, 5, -1, 0, 0, 0 },
        { "TT4 aniso max_lg 6, tol chosen", 4, 6, -1, 0, 0, 0 },
        { "TT4 aniso max_lg 5, ≤ 3.0 MB", 4, 5, -1, 3000000, 0, 0 },
        { "TT4 deep 8, ≤ 3.0 MB, 2 digits", 4, 5, -1, 3000000, 8, 2 },
        { "TT4 max_lg 5 deep 8, tol 0.05", 4, 5, 0.05, 0, 8, 0 },
        { "TT4 max_lg 5 deep 8, tol 0.03", 4, 5, 0.03, 0, 8, 0 },
        { "TT4 max_lg 5 deep 8, ≤ 5.0 MB", 4, 5, -1, 5000000, 8, 0 },
        { "TT4 max_lg 5 deep 8, ≤ 3.0 MB", 4, 5, -1, 3000000, 8, 0 }, /* the default, 3 */
        { "TT3 auto, ≤ 0.89 MB, 3 digits", 3, 0, -1, 445000, 0, 3 },   /* the option */
    };
    const row *rs = quick ? quick_rows : rows;
    int n = quick ? 1 : (int)(sizeof rows / sizeof rows[0]);
    if (one >= 0) /* one row in this process (for perf record) */
        return one < n ? run_row(&rows[one]) : 2;
    printf("bench_ttree: walter-iso (TT3 rf+tf) and aniso GGX (TT4 rf), 2 threads; held-out "
           "rel RMS in the worse argument order, 17 θi 2.5…82.5°\n");
    printf("%-28s %12s %9s %9s\n", "case", "bytes", "wall", "peak RSS");
    int rc = 0;
    for (int k = 0; k < n; k++)
        if ((!only4 || rs[k].rank == 4) && (!deep || rs[k].deep_lg) && (!tt3 || k < 2))
            rc |= run(&rs[k]);
    if (!quick && !deep && !tt3) {
        if (!only4)
            rc |= run_centre(3, 6);
        rc |= run_centre(4, 5);
    }
    if (!quick)
        printf("RADIANCE (notes/interp.md §2.1–2.2): t3 function g6 0.89 MB 10.4 s R 0.61; g7 7.1 MB "
               "25.8 s R 0.23; t4 function g5 3.0 MB 153 s R 0.439 (θi ≤ 77.5)\n");
    return rc;
}
