/* ttree_build.c — gn_ttree_build: tabulate one component of any gn_bsdf_src as an adaptive
 * RADIANCE tensor tree. The steps (files in ttree_build_internal.h): the scale of the
 * source (Σ weight·f² on a coarse grid), the master tree (adaptive top-down sampling with
 * cell means, threads, TT4 mirror symmetry), held-out pairs, byte-optimal pruning for a
 * Lagrange multiplier derived from the tolerance — or searched so that the held-out
 * relative RMS (worse argument order) meets error_budget at the fewest bytes — packing,
 * and the final figures measured on the packed tree through gn_ttree_pos/gn_ttree_lookup.
 * With deep_lg > max_lg the master (and the pruning) may go down to deep_lg, but beyond
 * max_lg only in cells whose samples vary like a peak's (ttree_master.c). With max_bytes
 * and a budget the tree cannot meet, the tree is the least-error one within the bound.
 *
 * Tolerance t means: a split is kept when it lowers the (query-weighted) relative mean
 * square error of the tree by more than t² per 10⁶ bytes of text it adds; t = 0 keeps every
 * split that changes a value (a uniform tree at max_lg wherever the source varies). */
#include "ttree_build_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

/* gn_ttree_opts.log_weight's default. walter-iso's interpolant at --max-bytes 440000, TT3,
 * against truth.txt, T rel / log RMS (R rel reversed): weight 0: 0.0642 / 0.856 (0.0895);
 * 0.01: 0.0653 / 0.419; 0.02: 0.0653 / 0.406; 0.05: 0.0658 / 0.393 (0.0890); 0.1: 0.0735 /
 * 0.388; 0.3: 0.0767 / 0.385 — the zeros outside the BTDF's cone, 72 % of the squared log
 * error before, no longer read 1.5e-3 from leaves straddling the cone's edge. */
#define TT_LOG_WEIGHT 0.05

void gn_ttree_opts_default(gn_ttree_opts *o)
{
    memset(o, 0, sizeof *o);
    o->rank = 4;
    o->max_lg = 0;
    o->tolerance = -1;
    o->error_budget = 0.05;
    o->reciprocal = 1;
    o->nthreads = 0;
    o->max_bytes = 0;
    o->max_master_nodes = (size_t)8 << 20;
    o->log_weight = TT_LOG_WEIGHT;
}

/* Σ weight·vol over the used grid (TT3: dimension 0's lower half) on the 2^(rank·lg) cells
 * of level lg: the log error's scale (no source evaluations). */
static double weight_total(const tt_fn *fn, int lg)
{
    int R = fn->rank;
    double w = ldexp(1.0, -lg), vol = pow(w, R), s = 0;
    size_t n = (size_t)1 << (R * lg);
    for (size_t j = 0; j < n; j++) {
        double lo[4];
        size_t r = j;
        for (int d = 0; d < R; d++) {
            lo[d] = (double)(r & (((size_t)1 << lg) - 1)) * w;
            r >>= lg;
        }
        if (R == 3 && lo[0] >= 0.5)
            continue;
        s += vol * tt_weight(fn, lo, w);
    }
    return s;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct prog {
    const gn_ttree_opts *o;
    double a, b; /* this stage maps to [a, b] */
} prog;

static void prog_cb(void *ctx, double f)
{
    prog *p = ctx;
    if (p->o->progress)
        p->o->progress(p->o->progress_ctx, p->a + (p->b - p->a) * f);
}

typedef struct mlook {
    const tt_master *ms;
    const uint8_t *mark;
} mlook;

static double look_master(const void *ctx, const double *x)
{
    const mlook *l = ctx;
    return tt_prune_lookup(l->ms, l->mark, x);
}

static double look_tree(const void *ctx, const double *x)
{
    return gn_ttree_lookup((const gn_ttree *)ctx, x);
}

#define TT_MEMO 128 /* the prunes of one master remembered for cap_tolerance's brackets */

/* Phase clocks and counts of one build (gn_ttree_stats t_*, prunes, scores), and the
 * (λ, estimated bytes) of the prunes of the current master (memo_n of them; reset when
 * the master changes). */
typedef struct phases {
    double pre, holdout, master, refine, choose, pack, score;
    int prunes, scores, refines;
    int memo_n;
    double memo_lam[TT_MEMO], memo_bytes[TT_MEMO];
} phases;

/* tt_prune, counted and remembered. */
static double prune_c(phases *ph, const tt_master *ms, double lam, uint8_t *mark, double *cost)
{
    ph->prunes++;
    double b = tt_prune(ms, lam, ms->max_lg, mark, cost, NULL);
    if (ph->memo_n < TT_MEMO) {
        ph->memo_lam[ph->memo_n] = lam;
        ph->memo_bytes[ph->memo_n++] = b;
    }
    return b;
}

/* From the remembered prunes, the tightest bracket of bound: the largest λ whose bytes
 * exceed it (*la, *ba) and the smallest whose bytes fit (*lb, *bb). The bytes fall as λ
 * grows, so any pair found brackets the crossing. Returns 1 when both ends were found. */
static int memo_bracket(const phases *ph, double bound, double *la, double *ba, double *lb,
                        double *bb)
{
    int fa = 0, fb = 0;
    for (int k = 0; k < ph->memo_n; k++) {
        double l = ph->memo_lam[k], b = ph->memo_bytes[k];
        if (b > bound && (!fa || l > *la))
            *la = l, *ba = b, fa = 1;
        if (b <= bound && (!fb || l < *lb))
            *lb = l, *bb = b, fb = 1;
    }
    return fa && fb && *la < *lb;
}

/* tt_holdout_score of the pruned master, counted. */
static double score_c(phases *ph, const tt_holdout *ho, const mlook *ml)
{
    double est;
    ph->scores++;
    tt_holdout_score(ho, look_master, ml, &est, NULL, NULL, NULL);
    return est;
}

/* Whether the source is reciprocal by itself, to rounding: f(i,o) and f(o,i) agree within
 * 1e-9 (relative to the larger, and to 1e-12 of the largest value seen) on 2048 seeded
 * random direction pairs of the component. A reciprocal tree then samples f(i,o) once
 * instead of averaging both orders (half the evaluations, the same values to rounding). */
static int probe_reciprocal(const tt_fn *fn, size_t *evals)
{
    const gn_bsdf_src *src = fn->src;
    uint64_t s = 0x9ec1b40c5eedull;
    double worst = 0, big = 0;
    for (int k = 0; k < 2048; k++) {
        double x[4], i[3], o[3];
        for (int d = 0; d < fn->rank; d++) {
            uint64_t z = (s += 0x9E3779B97F4A7C15ull);
            z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
            z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
            x[d] = (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
        }
        if (fn->rank == 3)
            x[0] *= 0.5; /* TT3: the used half of dimension 0 */
        tt_dirs(fn, x, i, o);
        double a = src->eval(src->ctx, i, o), b = src->eval(src->ctx, o, i);
        *evals += 2;
        if (!isfinite(a) || !isfinite(b))
            return 0;
        big = fmax(big, fmax(fabs(a), fabs(b)));
        worst = fmax(worst, fabs(a - b) / fmax(fmax(fabs(a), fabs(b)), 1e-300));
        if (worst > 1e-9 && fabs(a - b) > 1e-12 * big)
            return 0;
    }
    return big > 0;
}

/* λ per byte for tolerance t (see the file comment). */
static double lam_of(double t, double qtot)
{
    return t * t * qtot * 1e-6;
}

static int tree_depth(const gn_ttree *t, size_t n, int level)
{
    if (t->kid[n] < 0)
        return level + t->lg[n];
    int d = 0;
    for (int c = 0; c < 1 << t->rank; c++) {
        int k = tree_depth(t, (size_t)t->kid[n] + (size_t)c, level + 1);
        d = k > d ? k : d;
    }
    return d;
}

/* The smallest tolerance (to 0.1 % in log t, from 1e-4 up) whose pruned tree's estimated
 * bytes fit bound, or one whose bytes lie within 0.5 % under bound. The bytes fall as the
 * tolerance grows; from (a nearby tolerance: the budget's choice, or the previous bound's)
 * starts a bracket that widens ×8 a step, then regula falsi (Illinois) on log bytes against
 * log t closes it: 6–10 prunes where a bisection over 1e-4 … 1e6 took 15. When the prunes
 * of this master remembered in ph already bracket the bound (the size search's later
 * rounds, a bound met after the chooser's), the interpolation starts from that bracket
 * (walter-iso at 440 kB: 21 and 28 prunes for rf and tf where 30 and 51 were). */
static double cap_tolerance(phases *ph, const tt_master *ms, double qtot, double from, double bound,
                            uint8_t *mark, double *cost)
{
    const double tmin = log(1e-4), tmax = log(1e6), lb = log(bound), step = log(8.0);
#define CAP_F(t) (log(fmax(prune_c(ph, ms, lam_of(exp(t), qtot), mark, cost), 1)) - lb)
    double a, fa, b, fb; /* a: over the bound (f > 0), b: within (f ≤ 0) */
    double mla = 0, mba = 0, mlb = 0, mbb = 0;
    if (memo_bracket(ph, bound, &mla, &mba, &mlb, &mbb)) {
        /* earlier prunes of this master bracket the bound already (the size search's
         * rounds move it by a few per cent): straight to the interpolation. t of λ is
         * √(λ / (qtot·1e-6)) (lam_of's inverse) */
        a = 0.5 * log(mla / (qtot * 1e-6)), fa = log(fmax(mba, 1)) - lb;
        b = 0.5 * log(mlb / (qtot * 1e-6)), fb = log(fmax(mbb, 1)) - lb;
        if (!(a < b) || !isfinite(a) || !isfinite(b))
            goto fresh;
        goto close;
    }
fresh:;
    double x = log(fmin(fmax(from, 1e-4), 1e6)), fx = CAP_F(x);
    if (fx > 0) {
        a = x, fa = fx;
        for (;;) {
            b = fmin(a + step, tmax);
            fb = CAP_F(b);
            if (fb <= 0 || b >= tmax)
                break;
            a = b, fa = fb;
        }
        if (fb > 0)
            return exp(b);
    } else {
        b = x, fb = fx;
        for (;;) {
            if (fb > log(0.995) && b > tmin) { /* close under the bound already: probe */
                a = fmax(b - 1e-3, tmin);
                fa = CAP_F(a);
                if (fa > 0)
                    return exp(b);
                b = a, fb = fa;
                continue;
            }
            a = fmax(b - step, tmin);
            if (a >= b)
                return exp(b);
            fa = CAP_F(a);
            if (fa > 0)
                break;
            b = a, fb = fa;
        }
    }
close:;
    int side = 0;
    for (int it = 0; it < 40 && b - a > 1e-3 && fb <= log(0.995); it++) {
        double c = (a * fb - b * fa) / (fb - fa), w = b - a;
        if (!(c > a + 0.02 * w && c < b - 0.02 * w))
            c = c <= a + 0.02 * w ? a + 0.02 * w : b - 0.02 * w;
        double fc = CAP_F(c);
        if (fc <= 0) {
            b = c, fb = fc;
            if (side == -1)
                fa *= 0.5;
            side = -1;
        } else {
            a = c, fa = fc;
            if (side == 1)
                fb *= 0.5;
            side = 1;
        }
    }
#undef CAP_F
    return exp(b);
}

int gn_ttree_build(gn_ttree *t, gn_part part, const gn_bsdf_src *src, const gn_ttree_opts *o,
                   gn_ttree_stats *st, gn_err *e)
{
    double t0 = now();
    gn_ttree_opts def;
    if (!o) {
        gn_ttree_opts_default(&def);
        o = &def;
    }
    int R = o->rank;
    if (R != 3 && R != 4)
        return gn_err_set(e, GN_EINVAL, "ttree: rank %d: need 3 or 4", R);
    if ((int)part < 0 || (int)part > 3)
        return gn_err_set(e, GN_EINVAL, "ttree: part %d unknown", (int)part);
    if (!src || !src->eval)
        return gn_err_set(e, GN_EINVAL, "ttree: source without eval");
    int lg_cap = R == 3 ? 12 : 8;
    if (o->max_lg < 0 || o->max_lg > lg_cap)
        return gn_err_set(e, GN_ERANGE, "ttree: max_lg %d: need 0 (choose) … %d for rank %d",
                          o->max_lg, lg_cap, R);
    int choose = o->tolerance < 0 || !isfinite(o->tolerance);
    if (choose && !(o->error_budget > 0))
        return gn_err_set(e, GN_ERANGE, "ttree: error_budget %g: need > 0 to choose",
                          o->error_budget);
    int nth = o->nthreads;
    if (nth <= 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        nth = c < 1 ? 1 : c > 8 ? 8 : (int)c;
    }

    tt_master ms;
    memset(&ms, 0, sizeof ms);
    ms.rank = R;
    ms.fn.src = src;
    ms.fn.rank = R;
    ms.fn.zi = (part == GN_PART_RF || part == GN_PART_TF) ? 1 : -1;
    ms.fn.zo = (part == GN_PART_RF || part == GN_PART_TB) ? 1 : -1;
    ms.fn.recip = o->reciprocal && (part == GN_PART_RF || part == GN_PART_RB);
    ms.fn.src_recip = o->src_reciprocal != 0;
    size_t evals = 0;
    if (ms.fn.recip && !ms.fn.src_recip)
        ms.fn.src_recip = probe_reciprocal(&ms.fn, &evals);
    ms.max_lg = o->max_lg > 0 ? o->max_lg : (R == 3 ? 10 : 6);
    ms.min_lg = ms.max_lg < (R == 3 ? 4 : 3) ? ms.max_lg : (R == 3 ? 4 : 3);
    if (o->deep_lg < 0 || o->deep_lg > lg_cap)
        return gn_err_set(e, GN_ERANGE, "ttree: deep_lg %d: need 0 (none) … %d for rank %d",
                          o->deep_lg, lg_cap, R);
    ms.uni_lg = ms.max_lg;
    if (o->digits < 0 || o->digits == 1 || o->digits > 4)
        return gn_err_set(e, GN_ERANGE, "ttree: digits %d: need 0 (default) or 2 … 4", o->digits);
    /* the default: TT4 3 (each cell's value its mean to 0.5 %), TT3 4. Under a size bound
     * fewer pay: TT4 at 2, bench_ttree row 12 vs 16, 0.219 vs 0.223 at 3 MB; TT3 at 3,
     * row 17 vs 1, and T of the walter-iso interpolant at 440 kB 0.0545 vs 0.0667 (but its
     * reversed R 0.0907 vs 0.0891). Not the default there: a bounded build would then
     * differ from the unbounded one at its chosen tolerance (tests/ttree reuse), and the
     * 2-digit cells are no longer their means to 4 % (tests/ttree deep) */
    ms.digits = o->digits ? o->digits : R == 4 ? 3 : 4;
    if (o->deep_lg > ms.max_lg)
        ms.max_lg = o->deep_lg; /* the master's (and the pruning's) depth limit */
    double *qinv = NULL;
    phases ph;
    memset(&ph, 0, sizeof ph);
    double tc = now();
    /* every incidence weighs the same: for TT3 3× fewer bytes at the same per-incidence
     * error than absolute weights; for TT4 the same held-out error, but absolute weights
     * merge low-θ incident cells so coarsely that the albedo per cell is off by up to 6 % */
    if (tt_qinv_make(&ms.fn, R == 3 ? 128 : 16, R == 3 ? 64 : 32, &qinv, &evals))
        return gn_err_set(e, GN_ENOMEM, "ttree: out of memory");
    /* TT3 under a size bound: each incidence weighs the mean of its per-incidence weight
     * (1/∫f², relative to the mean column) and the summed measure's (1). A bounded tree
     * rarely meets the budget, and then what counts is its error on held-out pairs, which
     * sums over incidences (Σ(t−f)²/Σf²): there the grazing columns, whose peaks are
     * highest, carry most of the error, while 1/∫f² alone weighs them least, so the
     * pruning merged them in θi (walter-iso at 440 kB: one column 73.5°–75.9° holding the
     * mean of a peak that rises by half across it; 90 % of the squared error at θi 75°).
     * With the mean, R 0.123 → 0.094 as built (0.095 → 0.089 reversed); √(1/∫f²) did as
     * well at the measured incidences but 8 % worse at the unmeasured ones. Unbounded, the
     * chooser meets its per-incidence budget most cheaply with 1/∫f² alone, kept. */
    if (R == 3 && o->max_bytes)
        for (int c = 0; c < ms.fn.nq; c++)
            qinv[c] = 0.5 * (qinv[c] + 1);
    /* TT4: each incident cell weighs √(1/∫f²) (relative to the mean cell), between the
     * per-incidence weight and the summed measure's 1. 1/∫f² alone spends the bytes on
     * the incident cells whose peaks are lowest and merges the others in θi, while a
     * bounded tree's error on held-out incidences sums over its cells. bench_ttree row 12
     * (exact aniso GGX at 3 MB, 2 digits), held-out / 48 random θi ≤ 77.5°: 1/∫f² 0.2200
     * / 0.2225; √ 0.2184 / 0.2142 (CPU 35 → 24 s); (1/∫f² + 1)/2 0.2197 / 0.2157; with
     * log weight 0: 1/∫f² 0.219 / 0.221, √ 0.2183 / 0.2135, the mean 0.2185 / 0.2141, 1
     * 0.2186 / 0.2127 — but 1 merges the low-θ incident cells so coarsely that their
     * albedo is off by up to 6 % (above). Unbounded too (a bounded build must equal the
     * direct one at its tolerance, test_ttree_reuse): row 13 (tol 0.05) 2.233 MB 0.2268 /
     * 0.2389 → 1.995 MB 0.2281 / 0.2401. test_tt4e_spend. */
    if (R == 4)
        for (int c = 0; c < ms.fn.nq * ms.fn.nq; c++)
            qinv[c] = sqrt(qinv[c]);
    if (tt_wtab_make(&ms.fn, ms.max_lg)) {
        free(qinv);
        tt_wtab_free(&ms.fn);
        return gn_err_set(e, GN_ENOMEM, "ttree: out of memory");
    }
    double q = tt_qtot_estimate(&ms.fn, R == 3 ? 5 : 4, &evals);
    double split_bytes = (double)((1 << R) - 1) * 7;
    /* values below 2 % of the RMS level are never worth super-sampling */
    ms.ss_abs = 0.02 * sqrt(q / (R == 3 ? 0.5 : 1.0));
    ms.node_cap = o->max_master_nodes;
    /* the log error in the units of e: e/qtot + log_weight·el/Σ W, the relative mean
     * square error plus log_weight × the mean squared log error */
    if (o->log_weight > 0) {
        double wt = weight_total(&ms.fn, R == 3 ? 4 : 3);
        ms.lk = wt > 0 ? o->log_weight * q / wt : 0;
    }
    double tol = choose ? o->error_budget : o->tolerance, tol_m = choose ? 2 * tol : tol;
    if (o->sample_tolerance > 0)
        tol_m = o->sample_tolerance;
    double qtot = q;
    ph.pre = now() - tc;
    tc = now();

    tt_holdout ho;
    int rc = tt_holdout_make(&ho, &ms.fn, R == 3 ? 16384 : 12288,
                             0x7e57ab1e5eedull + (uint64_t)part, &evals);
    if (rc) {
        free(qinv);
        tt_wtab_free(&ms.fn);
        return gn_err_set(e, GN_ENOMEM, "ttree: out of memory for the held-out pairs");
    }
    ph.holdout = now() - tc;
    uint8_t *mark = NULL;
    double *cost = NULL, est = 0, prev_est = INFINITY, bytes = 0, cap_bound = 0;
    int capped = 0;
    size_t prev_nodes = 0;
    /* Choosing: the master is sampled finely enough for tolerances down to tol_m (first
     * 2 × the budget); when the choice ends near tol_m, or misses the budget while a finer
     * tolerance still lowers the error, the master is rebuilt with tol_m / 4 (at most
     * three times): the work grows only as far as the answer needs. A rebuild refines the
     * master in place (tt_master_refine: only the new cells are sampled), with the same
     * result as building it at tol_m / 4 from the start. */
    for (int attempt = 0;; attempt++) {
        double thr = 0.25 * lam_of(tol_m, q) * split_bytes;
        static const double stage[5] = {0, 0.4, 0.65, 0.8, 0.9};
        prog pg = {.o = o, .a = stage[attempt], .b = stage[attempt + 1]};
        tc = now();
        if (attempt == 0) {
            ms.thr = thr;
            rc = tt_master_build(&ms, nth, o->progress ? prog_cb : NULL, &pg);
            ph.master += now() - tc;
        } else {
            rc = tt_master_refine(&ms, thr, nth, o->progress ? prog_cb : NULL, &pg);
            ph.refine += now() - tc;
            ph.refines++;
        }
        tc = now();
        free(mark);
        free(cost);
        mark = rc ? NULL : malloc(ms.n ? ms.n : 1);
        cost = rc ? NULL : malloc((ms.n ? ms.n : 1) * sizeof *cost);
        if (rc || !mark || !cost) {
            free(mark);
            free(cost);
            tt_holdout_free(&ho);
            tt_master_free(&ms);
            free(qinv);
            tt_wtab_free(&ms.fn);
            return gn_err_set(e, GN_ENOMEM, "ttree: out of memory building the master tree");
        }
        evals += ms.evals;
        ms.evals = 0;
        ph.memo_n = 0; /* a new master: its prunes differ */
        qtot = ms.qtot > 0 ? ms.qtot : q;
        mlook ml = {.ms = &ms, .mark = mark};
        if (!choose) {
            bytes = prune_c(&ph, &ms, lam_of(tol, qtot), mark, cost);
            ph.choose += now() - tc;
            break;
        }
        /* the largest tolerance (smallest tree) whose held-out error meets the budget */
        double lo = log(1e-4), hi = log(10.0);
        double fine_bytes = prune_c(&ph, &ms, lam_of(exp(lo), qtot), mark, cost);
        est = score_c(&ph, &ho, &ml);
        int met = est <= o->error_budget;
        double fine_est = est, coarser_est = est;
        if (!met) { /* does the tolerance still matter, or only the depth? */
            prune_c(&ph, &ms, lam_of(4 * tol_m, qtot), mark, cost);
            coarser_est = score_c(&ph, &ho, &ml);
        }
        /* an unreachable budget: the smallest tree within 3 % of the best reachable error
         * (the finest tree costs many times the bytes for the last few per cent) — or,
         * with a size bound, the least error within it (below) */
        double target = met ? o->error_budget : 1.03 * est;
        if (!met && o->max_bytes)
            hi = lo; /* the finest tolerance, then capped to the bound */
        /* met under a size bound: the bound's tolerance first. Where the budget's tolerance
         * lies below it the tree is capped to it anyway (the search below would be spent);
         * else the budget's lies above and is searched from there */
        double pre_cap = 0, pre_cur = 0;
        if (met && o->max_bytes && fine_bytes > (double)o->max_bytes) {
            double tcap = cap_tolerance(&ph, &ms, qtot, tol_m, (double)o->max_bytes, mark, cost);
            prune_c(&ph, &ms, lam_of(tcap, qtot), mark, cost);
            double ec = score_c(&ph, &ho, &ml);
            if (ec <= target)
                lo = log(tcap);
            else
                pre_cap = tcap, pre_cur = ec, hi = lo;
        }
        for (int it = 0; it < 16 && hi - lo > 0.005; it++) { /* t to 0.5 % */
            double mid = 0.5 * (lo + hi);
            prune_c(&ph, &ms, lam_of(exp(mid), qtot), mark, cost);
            est = score_c(&ph, &ho, &ml);
            if (est <= target)
                lo = mid;
            else
                hi = mid;
        }
        tol = exp(lo);
        double cur = fine_est;
        if (pre_cap > 0) { /* capped to the bound's tolerance, scored above */
            tol = pre_cap;
            bytes = prune_c(&ph, &ms, lam_of(tol, qtot), mark, cost);
            capped = 1;
            cap_bound = (double)o->max_bytes;
            cur = pre_cur;
        } else {
            bytes = prune_c(&ph, &ms, lam_of(tol, qtot), mark, cost);
            capped = o->max_bytes && bytes > (double)o->max_bytes;
        }
        if (capped && pre_cap == 0) {
            cap_bound = (double)o->max_bytes;
            tol = cap_tolerance(&ph, &ms, qtot, tol, cap_bound, mark, cost);
            bytes = prune_c(&ph, &ms, lam_of(tol, qtot), mark, cost);
            cur = score_c(&ph, &ho, &ml);
        }
        ph.choose += now() - tc;
        /* rebuild finer? */
        int limited = (met || capped) ? tol < 1.5 * tol_m : fine_est < 0.95 * coarser_est;
        int helps = met && !capped ? 1 : cur < 0.97 * prev_est;
        /* a refinement (tol_m / 4) multiplies the master's nodes by about 4 (3.4 … 4.6 ×
         * measured; the last refinement's factor once there was one). One that would reach
         * the node cap stops part way, some regions refined and others not, and a master
         * cut off so can give worse trees than a coarser complete one (the demo's t_front,
         * TT3, at the 1 MB cap: 0.131 by the held-out estimate from a master cut off at
         * 8.4 M nodes, 0.075 from a complete one of 0.74 M); and it costs the most (there
         * 2.3 → 8.4 M nodes, 7 of the build's 10 s, for the same chosen tree within 1 %):
         * not started */
        double grow = attempt > 0 && prev_nodes > 0 ? (double)ms.n / (double)prev_nodes : 4.5;
        int fits = !ms.node_cap || (double)ms.n * grow <= (double)ms.node_cap;
        if (!limited || attempt >= 3 || (attempt > 0 && !helps) || ms.capped || !fits)
            break; /* (a master at its node cap cannot be refined further) */
        prev_est = cur;
        prev_nodes = ms.n;
        tol_m /= 4;
    }
    (void)bytes;
    tc = now();
    rc = tt_pack(&ms, mark, t);
    /* the size bound is on the packed text (leaf grids print fewer bytes than the pruning
     * estimate): search the estimate's bound nb whose packed text lands within 1 % under
     * the bound — a bracket of (nb, packed bytes) that fit (lo) and that do not (hi),
     * closed by interpolation in log bytes against log nb (a plain rescale by the measured
     * ratio, the first step, can overshoot: the ratio moves with the tree), at most 8
     * rounds; the best fitting tree is kept */
    double lo_nb = 0, lo_act = 0, hi_nb = 0, hi_act = 0;
    if (!rc && capped) {
        double actual = (double)gn_ttree_text_bytes(t);
        if (actual <= (double)o->max_bytes)
            lo_nb = cap_bound, lo_act = actual;
        else
            hi_nb = cap_bound, hi_act = actual;
    }
    for (int round = 0; !rc && capped && round < 8; round++) {
        double mb = (double)o->max_bytes, want = 0.995 * mb, nb;
        if (lo_nb > 0 && lo_act > 0.99 * mb)
            break;
        if (lo_nb > 0 && hi_nb > 0) {
            if (hi_nb / lo_nb < 1.0005)
                break; /* the bracket is closed: lo is as close as the pruning gets */
            double f =
                (log(want) - log(fmax(lo_act, 1))) / (log(fmax(hi_act, 1)) - log(fmax(lo_act, 1)));
            f = f < 0.05 ? 0.05 : f > 0.95 ? 0.95 : f;
            nb = exp(log(lo_nb) + f * (log(hi_nb) - log(lo_nb)));
        } else if (lo_nb > 0) {
            nb = lo_nb * want / fmax(lo_act, 1);
        } else {
            nb = hi_nb * want / fmax(hi_act, 1);
        }
        double nt = cap_tolerance(&ph, &ms, qtot, tol, nb, mark, cost);
        prune_c(&ph, &ms, lam_of(nt, qtot), mark, cost);
        gn_ttree tmp;
        gn_ttree_init(&tmp, R);
        rc = tt_pack(&ms, mark, &tmp);
        if (rc)
            break;
        double a = (double)gn_ttree_text_bytes(&tmp);
        if (a <= mb) {
            if (a > lo_act || lo_nb == 0) { /* the best fitting tree so far */
                gn_ttree_free(t);
                *t = tmp;
                tol = nt;
                cap_bound = nb;
                lo_nb = nb, lo_act = a;
            } else {
                gn_ttree_free(&tmp);
                if (a == lo_act)
                    break; /* nb moved, the tree did not: the pruning's step */
            }
        } else {
            hi_nb = nb, hi_act = a;
            if (lo_nb == 0) { /* still over: t is the latest, tightened further */
                gn_ttree_free(t);
                *t = tmp;
                tol = nt;
                cap_bound = nb;
            } else {
                gn_ttree_free(&tmp);
            }
        }
    }
    /* the size search may end on another tree than the one the chooser scored: its error
     * estimate is the kept tree's */
    if (!rc && capped && choose)
        tt_holdout_score(&ho, look_tree, t, &est, NULL, NULL, NULL);
    /* TT3 reflection: a query with one direction exactly normal reads the mean of the four
     * cells at the out centre (tt_centre_even: the mirror peak at small θi) — unless that
     * would lift the held-out error (which never queries exactly normal, so it only sees
     * the forward cost) over a budget the tree met: then the values stay as pruned.
     * Transmission keeps the upper quadrant: there the four cells of a size-capped tree
     * are coarse and their mean moved a normal-out query of the exact Walter BTDF from
     * within 15 % to 34 % (test_export_files) */
    if (!rc && R == 3 && (part == GN_PART_RF || part == GN_PART_RB)) {
        float *keep = malloc((t->nval ? t->nval : 1) * sizeof *keep);
        double before = 0, after = 0;
        if (!keep) {
            rc = GN_ENOMEM;
        } else {
            memcpy(keep, t->val, t->nval * sizeof *keep);
            if (choose)
                tt_holdout_score(&ho, look_tree, t, &before, NULL, NULL, NULL);
            rc = tt_centre_even(t, ms.digits);
            if (!rc && choose) {
                tt_holdout_score(&ho, look_tree, t, &after, NULL, NULL, NULL);
                if (before <= o->error_budget && after > o->error_budget)
                    memcpy(t->val, keep, t->nval * sizeof *keep);
            }
            free(keep);
        }
    }
    ph.pack = now() - tc;
    size_t master_nodes = ms.n, work_bytes = ms.work_bytes + ms.n * (1 + sizeof *cost);
    free(mark);
    free(cost);
    tt_master_free(&ms);
    free(qinv);
    tt_wtab_free(&ms.fn);
    if (rc) {
        tt_holdout_free(&ho);
        return gn_err_set(e, rc, "ttree: out of memory packing the tree");
    }
    double gap = 0;
    tc = now();
    tt_holdout_score(&ho, look_tree, t, &est, NULL, &gap, NULL);
    ph.score = now() - tc;
    tt_holdout_free(&ho);
    if (o->progress)
        o->progress(o->progress_ctx, 1.0);
    if (st) {
        memset(st, 0, sizeof *st);
        st->nodes = t->nnodes;
        for (size_t k = 0; k < t->nnodes; k++)
            st->leaves += t->kid[k] < 0;
        st->values = t->nval;
        st->text_bytes = gn_ttree_text_bytes(t);
        st->max_lg = tree_depth(t, 0, 0);
        st->tolerance = tol;
        st->sample_tolerance = tol_m;
        st->evals = evals;
        st->est_rel_rms = est;
        st->recip_gap = gap;
        st->master_nodes = master_nodes;
        st->work_bytes = work_bytes;
        struct rusage ru;
        if (getrusage(RUSAGE_SELF, &ru) == 0)
            st->peak_rss_kb = ru.ru_maxrss;
        st->seconds = now() - t0;
        st->t_pre = ph.pre;
        st->t_holdout = ph.holdout;
        st->t_master = ph.master;
        st->t_refine = ph.refine;
        st->t_choose = ph.choose;
        st->t_pack = ph.pack;
        st->t_score = ph.score;
        st->prunes = ph.prunes;
        st->scores = ph.scores;
        st->refines = ph.refines;
        st->src_reciprocal = ms.fn.src_recip;
        st->master_capped = ms.capped;
    }
    return 0;
}
