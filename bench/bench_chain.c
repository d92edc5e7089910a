/* bench_chain.c — the data-driven chain of issue 10 on one Mountain set, stage by stage:
 * load + weights, WKB14 interpolation, tensor trees (chosen depth and fixed depths), XML
 * write and read back, with wall time, peak memory, bytes and held-out errors against the
 * set's truth.txt (measured incidences) and against the exact model of its params.json at
 * incidences that were NOT measured, in both argument orders (RADIANCE renders with the
 * view vector in the incident slot), plus R(θi)/T(θi) of interpolant and tree against the
 * model's quadrature (gn_walter_albedo).
 *   bench_chain DIR [K ...]      DIR: e.g. ../shared/data/mountain/walter-iso; K: also trees
 *                                at fixed depth 2^K (default: only the chosen one)
 *   bench_chain DIR --score FILE ...  score files made elsewhere (RADIANCE's bsdf2ttree
 *                                output, say) on the same held-out sets, both orders, with
 *                                the same per-θi breakdown and albedo; no interpolation
 *   bench_chain --two-lobe [K ...]  a synthetic material of two GGX lobes of different
 *                                roughness that one Walter lobe cannot represent
 *                                (BENCH_CHAIN_DUMP=DIR also writes its samples, held-out
 *                                ones left out, as Mountain files DIR/r_TT_PPP.txt for
 *                                RADIANCE's pabopto2bsdf; --two-lobe --score FILE ... works).
 *   bench_chain --cache2 INTERP DIR [N:RES ...]  the anisotropic slice cache
 *                                (post/srccache2.c) of a saved interpolant at N² node cells
 *                                and RES² table cells (default 32:128; N:RES:t build time
 *                                and evaluation cost only, N:RES:a advected only, the
 *                                interpolant not scored), advected and plain:
 *                                build wall/CPU, bytes, rel RMS against the interpolant at
 *                                random pairs at and between nodes, errors on DIR's truth.txt
 *                                and on the model of its params.json at unmeasured θi. */
#include "pabopto.h"
#include "post.h"

#include <dirent.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#define DEG (M_PI / 180.0)

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static long rss_mb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The exact material: one model (params.json) or the sum of two. */
typedef struct truth_model {
    gn_walter m[2];
    int n;
} truth_model;

static double tm_eval(void *ctx, const double i[3], const double o[3])
{
    const truth_model *t = ctx;
    double f = 0;
    for (int k = 0; k < t->n; k++)
        f += gn_walter_value(&t->m[k], i, o);
    return f;
}

static int load_params(const char *dir, truth_model *t)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/params.json", dir);
    json_error_t je;
    json_t *o = json_load_file(path, 0, &je);
    if (!o)
        return -1;
    json_t *p = json_object_get(o, "params");
    gn_walter_params q;
    memset(&q, 0, sizeof q);
    gn_err e;
    if (gn_model_from_name(json_string_value(json_object_get(o, "model")), &q.model, &e))
        return -1;
#define G(k) json_number_value(json_object_get(p, k))
    q.kd = G("kd"), q.ksr = G("ksr"), q.f0r = G("f0r"), q.alpha_r = G("alpha_r");
    q.alpha_rx = json_object_get(p, "alpha_rx") ? G("alpha_rx") : q.alpha_r;
    q.alpha_ry = json_object_get(p, "alpha_ry") ? G("alpha_ry") : q.alpha_r;
    q.kst = G("kst"), q.f0t = G("f0t"), q.alpha_t = G("alpha_t"), q.eta_i = 1,
    q.eta_o = G("eta"), q.kdt = G("kdt");
#undef G
    json_decref(o);
    t->n = 1;
    return gn_walter_init(&t->m[0], &q, &e);
}

/* Held-out points at incidences between the measured ones: per incidence 1000 directions
 * uniform in solid angle up to θo 85° and 1000 within 15° of the specular peak (or the
 * transmitted peak of the source's maximum), exact values of the model. */
static void unmeasured_truth(const truth_model *tm, const double *ti, const double *pi, int n,
                             int transmits, gn_truth *t)
{
    uint64_t s = 12345;
#define U() ((s = s * 6364136223846793005ull + 1442695040888963407ull), (double)(s >> 11) / 9007199254740992.0)
    for (int k = 0; k < n; k++) {
        double i[3];
        gn_dir_from_pab(ti[k], pi[k], i);
        for (int side = 0; side < 1 + transmits; side++)
            for (int j = 0; j < 2000; j++) {
                double o[3];
                if (j < 1000) {
                    double z = cos(85 * DEG) + (1 - cos(85 * DEG)) * U(), ph = 2 * M_PI * U();
                    double r = sqrt(fmax(0, 1 - z * z));
                    o[0] = r * cos(ph), o[1] = r * sin(ph), o[2] = side ? -z : z;
                } else {
                    double c[3] = {-i[0], -i[1], side ? -i[2] : i[2]}; /* mirror / undeviated */
                    if (side) { /* refracted direction for η = 1.5 */
                        double st = sqrt(i[0] * i[0] + i[1] * i[1]) / 1.5;
                        double sc = sqrt(i[0] * i[0] + i[1] * i[1]);
                        c[0] = sc > 0 ? -i[0] / sc * st : 0, c[1] = sc > 0 ? -i[1] / sc * st : 0;
                        c[2] = -sqrt(1 - st * st);
                    }
                    double rho = 15 * DEG * sqrt(U()), ph = 2 * M_PI * U();
                    double a[3] = {1, 0, 0};
                    if (fabs(c[0]) > 0.9)
                        a[0] = 0, a[1] = 1;
                    double d = a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
                    for (int q = 0; q < 3; q++)
                        a[q] -= d * c[q];
                    double l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
                    for (int q = 0; q < 3; q++)
                        a[q] /= l;
                    double b[3] = {c[1] * a[2] - c[2] * a[1], c[2] * a[0] - c[0] * a[2],
                                   c[0] * a[1] - c[1] * a[0]};
                    for (int q = 0; q < 3; q++)
                        o[q] = cos(rho) * c[q] + sin(rho) * (cos(ph) * a[q] + sin(ph) * b[q]);
                    if ((o[2] > 0) != (side == 0) || fabs(o[2]) < cos(85 * DEG))
                        continue;
                }
                double th, ph;
                gn_dir_to_pab(o, &th, &ph);
                if (t->n == t->cap) {
                    t->cap = t->cap ? 2 * t->cap : 8192;
                    t->v = realloc(t->v, t->cap * 5 * sizeof *t->v);
                }
                double *v = t->v + 5 * t->n++;
                v[0] = ti[k], v[1] = pi[k], v[2] = th, v[3] = ph;
                double oo[3];
                gn_dir_from_pab(th, ph, oo);
                v[4] = tm_eval((void *)tm, i, oo);
            }
    }
#undef U
}

static void print_err(const char *what, const char *side, const gn_herr2 *h)
{
    printf("  %-34s %-4s n %6zu  rel-RMS %.4f  log-RMS %.4f", what, side, h->fwd.n,
           h->fwd.rel_rms, h->fwd.log_rms);
    if (h->rev.n && (h->rev.rel_rms != h->fwd.rel_rms || h->recip_gap > 0))
        printf("  | reversed rel-RMS %.4f  log-RMS %.4f  worse %.4f  gap %.2g", h->rev.rel_rms,
               h->rev.log_rms, fmax(h->fwd.rel_rms, h->rev.rel_rms), h->recip_gap);
    printf("\n");
}

static void score(const char *what, const gn_bsdf_src *src, unsigned parts, const gn_truth *t1,
                  const gn_truth *t2, int reverse_t)
{
    for (int side = 0; side < 2; side++) {
        unsigned mask = side ? (1u << GN_PART_TF) : (1u << GN_PART_RF);
        if (!(parts & mask))
            continue;
        int hemi = side ? 't' : 'r';
        gn_herr2 h;
        char w[128];
        if (t1) {
            gn_truth_errors(t1, src, hemi, side == 0 || reverse_t, &h);
            snprintf(w, sizeof w, "%s, measured θi", what);
            print_err(w, side ? "T" : "R", &h);
        }
        if (t2) {
            gn_truth_errors(t2, src, hemi, side == 0 || reverse_t, &h);
            snprintf(w, sizeof w, "%s, unmeasured θi", what);
            print_err(w, side ? "T" : "R", &h);
        }
    }
}

/* Where the error sits: per incident θ of the truth (its first column), the relative RMS
 * in that group and its share of the total Σ(f̂ − f)² — reflection pairs as built (i, o)
 * and reversed (o, i), then transmission pairs as built only (the reversed order is the
 * other block) when the set has them. */
static void breakdown(const char *what, const gn_bsdf_src *src, const gn_truth *t)
{
    for (int side = 0; side < 2; side++) {
        double th[64], e2[64][2], f2[64], tot[2] = {0, 0};
        int nth = 0;
        for (size_t k = 0; k < t->n; k++) {
            const double *v = t->v + 5 * k;
            double i[3], o[3];
            gn_dir_from_pab(v[0], v[1], i);
            gn_dir_from_pab(v[2], v[3], o);
            if ((i[2] * o[2] <= 0) != side)
                continue;
            int g = 0;
            while (g < nth && th[g] != v[0])
                g++;
            if (g == nth) {
                if (nth == 64)
                    continue;
                th[nth] = v[0], e2[nth][0] = e2[nth][1] = f2[nth] = 0, nth++;
            }
            double a = src->eval(src->ctx, i, o) - v[4];
            double b = side ? a : src->eval(src->ctx, o, i) - v[4];
            e2[g][0] += a * a, e2[g][1] += b * b, f2[g] += v[4] * v[4];
            tot[0] += a * a, tot[1] += b * b;
        }
        if (!nth)
            continue;
        if (side) {
            printf("  %s T per θi (rel-RMS, share of Σerr²):", what);
            for (int g = 0; g < nth; g++)
                printf(" %g: %.3f (%.0f%%)", th[g], sqrt(e2[g][0] / f2[g]),
                       100 * e2[g][0] / tot[0]);
        } else {
            printf("  %s R per θi (rel-RMS as built / reversed, share of Σerr²):", what);
            for (int g = 0; g < nth; g++)
                printf(" %g: %.3f/%.3f (%.0f%%/%.0f%%)", th[g], sqrt(e2[g][0] / f2[g]),
                       sqrt(e2[g][1] / f2[g]), 100 * e2[g][0] / tot[0],
                       100 * e2[g][1] / tot[1]);
        }
        printf("\n");
    }
}

static void albedo(const char *what, const gn_bsdf_src *src, const truth_model *tm, int transmits,
                   double thmax)
{
    double emax_r = 0, emax_t = 0;
    printf("  %s albedo (θi: R est/true, T est/true):", what);
    for (double th = 0; th <= thmax + 1e-9; th += 15) {
        double i[3];
        gn_dir_from_pab(th, 0, i);
        double R, T, Rt = 0, Tt = 0;
        gn_src_albedo(src, i, 384, &R, &T);
        for (int k = 0; k < tm->n; k++) {
            double a, b;
            gn_walter_albedo(&tm->m[k], i, 0, &a, &b);
            Rt += a, Tt += b;
        }
        printf(" %g: %.4f/%.4f", th, R, Rt);
        if (transmits)
            printf(" %.4f/%.4f", T, Tt);
        emax_r = fmax(emax_r, fabs(R - Rt) / Rt);
        if (transmits && Tt > 0)
            emax_t = fmax(emax_t, fabs(T - Tt) / Tt);
    }
    printf("\n    max relative error R %.2f %%", 100 * emax_r);
    if (transmits)
        printf(", T %.2f %%", 100 * emax_t);
    printf("\n");
}

/* CPU seconds of the process, all threads (steadier than the wall on a shared machine). */
static double cpu_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU nanoseconds per src->eval over n pseudo-random reflection pairs (front hemisphere;
 * the directions' making included). */
static double ns_per_eval(const gn_bsdf_src *src, int n, double *sum)
{
    uint64_t s = 777;
    double acc = 0, t0 = cpu_s();
    for (int k = 0; k < n; k++) {
        double v[4];
        for (int j = 0; j < 4; j++) {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            v[j] = (double)(s >> 11) * 0x1.0p-53;
        }
        double zi = 0.05 + 0.95 * v[0], zo = 0.05 + 0.95 * v[1];
        double i[3] = {sqrt(1 - zi * zi) * cos(2 * M_PI * v[2]), sqrt(1 - zi * zi) * sin(2 * M_PI * v[2]), zi};
        double o[3] = {sqrt(1 - zo * zo) * cos(2 * M_PI * v[3]), sqrt(1 - zo * zo) * sin(2 * M_PI * v[3]), zo};
        acc += src->eval(src->ctx, i, o);
    }
    *sum = acc;
    return 1e9 * (cpu_s() - t0) / n;
}

/* CPU nanoseconds per src->slice_eval as the tree builder reads a source: ns slices at
 * pseudo-random front incidences, each evaluated at the centres of 32 × 32 Shirley–Chiu
 * cells of both out hemispheres (reflection and transmission; slice_new/free included). */
static double ns_per_slice_eval(const gn_bsdf_src *src, int ns, double *sum)
{
    uint64_t s = 778;
    double acc = 0, t0 = cpu_s();
    long m = 0;
    for (int k = 0; k < ns; k++) {
        double v[2];
        for (int j = 0; j < 2; j++) {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            v[j] = (double)(s >> 11) * 0x1.0p-53;
        }
        double zi = 0.05 + 0.95 * v[0];
        double i[3] = {sqrt(1 - zi * zi) * cos(2 * M_PI * v[1]), sqrt(1 - zi * zi) * sin(2 * M_PI * v[1]), zi};
        void *sl = src->slice_new(src->ctx, i);
        if (!sl)
            return -1;
        for (int a = 0; a < 32; a++)
            for (int b = 0; b < 32; b++) {
                double d[2];
                gn_sc_square_to_disk((a + 0.5) / 32, (b + 0.5) / 32, d);
                double z = sqrt(fmax(0, 1 - d[0] * d[0] - d[1] * d[1]));
                double o[3] = {d[0], d[1], z};
                acc += src->slice_eval(sl, o);
                o[2] = -z;
                acc += src->slice_eval(sl, o);
                m += 2;
            }
        src->slice_free(sl);
    }
    *sum = acc;
    return 1e9 * (cpu_s() - t0) / (double)m;
}

static int tree(gn_repr *ip, int rank, int lg, const char *path, const gn_truth *t1,
                const gn_truth *t2, const truth_model *tm, int transmits, double thmax)
{
    gn_err e;
    gn_err_clear(&e);
    gn_bxml x;
    gn_bxml_init(&x, rank == 3 ? GN_BXML_TT3 : GN_BXML_TT4);
    snprintf(x.name, sizeof x.name, "bench");
    gn_bsdf_src src;
    gn_repr_src(ip, 90, &src);
    double t0 = now();
    char what[64];
    gn_src_cache *cache = NULL;
    gn_src_cache2 *cache2 = NULL;
    if (ip->isotropic && t1 && getenv("BENCH_CHAIN_CACHES")) {
        /* where the cache's own error comes from: "step:res,step:res,..." */
        const char *p = getenv("BENCH_CHAIN_CACHES");
        double stp;
        int rs, used;
        while (sscanf(p, "%lf:%d%n", &stp, &rs, &used) == 2) {
            gn_src_cache *c2 = NULL;
            double c0 = cpu_s();
            if (!gn_src_cache_new(&src, stp, rs, 1, 0, &c2, &e)) {
                gn_bsdf_src s2;
                gn_src_cache_src(c2, &s2);
                char w[64];
                snprintf(w, sizeof w, "cache %g° %d² (cpu %.2f s)", stp, rs, cpu_s() - c0);
                breakdown(w, &s2, t1);
                gn_src_cache_free(c2);
            }
            p += used;
            if (*p == ',')
                p++;
        }
    }
    if (ip->isotropic) { /* as gonio ttree reads an isotropic interpolant */
        double c0 = cpu_s();
        if (gn_src_cache_new(&src, 1.0, 256, 1, 0, &cache, &e)) {
            fprintf(stderr, "bench_chain: cache: %s\n", e.msg);
            return 1;
        }
        double tc = now() - t0, cc = cpu_s() - c0, sum;
        gn_src_cache_src(cache, &src);
        double ns = ns_per_eval(&src, 1000000, &sum), sum2 = 0;
        double ns2 = ns_per_slice_eval(&src, 1000, &sum2);
        printf("  slice cache %.2f s (cpu %.2f s), cpu %.0f ns per reflection eval (sum %.6g), "
               "%.0f ns per slice value (sum %.6g)\n",
               tc, cc, ns, sum, ns2, sum2);
        if (t1)
            breakdown("slice cache", &src, t1);
        t0 = now();
    } else { /* as gonio ttree reads an anisotropic interpolant: the 2-D slice cache */
        double c0 = cpu_s();
        if (gn_src_cache2_new(&src, 32, 64, 1, 0, 0, &cache2, &e)) {
            fprintf(stderr, "bench_chain: cache2: %s\n", e.msg);
            return 1;
        }
        gn_src_cache2_src(cache2, &src);
        printf("  2-D slice cache %.2f s (cpu %.2f s)\n", now() - t0, cpu_s() - c0);
        t0 = now();
    }
    for (int p = 0; p < 4; p++) {
        if (!(ip->parts & (1u << p)))
            continue;
        gn_ttree_opts o;
        gn_ttree_opts_default(&o);
        o.rank = rank;
        if (lg) {
            o.max_lg = lg;
            o.tolerance = 0;
        } else if (rank == 3) {
            /* R + T within RADIANCE's -g 6 file (0.89 MB), the bytes used: compared at
             * equal bytes, a budget no component meets at that size */
            o.max_bytes = 440000;
            o.error_budget = 0.01;
        } else { /* gonio ttree's TT4 of an interpolant: a plain 2^6 grid pruned to 3 MB */
            o.max_lg = 6;
            o.max_bytes = 3000000;
            o.digits = 2;
        }
        o.src_reciprocal = 1; /* the interpolant's reflection is reciprocal itself */
        gn_ttree_stats st;
        if (gn_ttree_build(&x.tt[p], (gn_part)p, &src, &o, &st, &e)) {
            fprintf(stderr, "bench_chain: ttree: %s\n", e.msg);
            return 1;
        }
        x.has[p] = 1;
        printf("  tree %s: max_lg %d tolerance %.3g leaves %zu values %zu, %.2f s, "
               "vs interpolant rel-RMS %.4f gap %.2g\n",
               gn_part_name((gn_part)p), st.max_lg, st.tolerance, st.leaves, st.values,
               st.seconds, st.est_rel_rms, st.recip_gap);
    }
    double tb = now() - t0;
    gn_src_cache_free(cache);
    gn_src_cache2_free(cache2);
    long long bytes = 0;
    if (gn_bxml_write(&x, path, &bytes, &e)) {
        fprintf(stderr, "bench_chain: write: %s\n", e.msg);
        return 1;
    }
    gn_bxml_free(&x);
    gn_repr xr;
    if (gn_repr_open(path, &xr, &e)) {
        fprintf(stderr, "bench_chain: read back: %s\n", e.msg);
        return 1;
    }
    snprintf(what, sizeof what, "TT%d %s", rank, lg ? "fixed" : "chosen");
    printf("%s%s%d: build %.2f s, XML %lld bytes, peak RSS %ld MB\n", what, lg ? " 2^" : "",
           lg, tb, bytes, rss_mb());
    gn_bsdf_src xs;
    gn_repr_src(&xr, 0, &xs);
    double ts0 = now(), cs0 = cpu_s();
    score(what, &xs, xr.parts, t1, t2, 1);
    printf("  scoring the XML: %.2f s (cpu %.2f s)\n", now() - ts0, cpu_s() - cs0);
    if (t1)
        breakdown(what, &xs, t1);
    albedo(what, &xs, tm, transmits, thmax);
    gn_repr_close(&xr);
    return 0;
}

static double u2(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* rel RMS of a against the interpolant's eval b at 2000 reflection pairs, i at a node of
 * the n² square grid (at_nodes) or uniform up to θ 60°, o uniform up to θ 85°. */
static double cache2_vs_interp(const gn_bsdf_src *a, const gn_bsdf_src *b, int n, int at_nodes,
                               uint64_t *s)
{
    double se = 0, sy = 0;
    for (int k = 0; k < 2000; k++) {
        double i[3], o[3];
        if (at_nodes) {
            double p[2];
            for (;;) {
                double a = (double)(int)(u2(s) * (n + 1)) / n;
                gn_sc_square_to_disk(a, (double)(int)(u2(s) * (n + 1)) / n, p);
                if (hypot(p[0], p[1]) <= sin(60 * DEG))
                    break;
            }
            i[0] = p[0], i[1] = p[1], i[2] = sqrt(fmax(0, 1 - p[0] * p[0] - p[1] * p[1]));
        } else {
            double z = cos(60 * DEG) + (1 - cos(60 * DEG)) * u2(s), ph = 2 * M_PI * u2(s);
            i[0] = sqrt(1 - z * z) * cos(ph), i[1] = sqrt(1 - z * z) * sin(ph), i[2] = z;
        }
        double z = cos(85 * DEG) + (1 - cos(85 * DEG)) * u2(s), ph = 2 * M_PI * u2(s);
        o[0] = sqrt(1 - z * z) * cos(ph), o[1] = sqrt(1 - z * z) * sin(ph), o[2] = z;
        double f = a->eval(a->ctx, i, o), y = b->eval(b->ctx, i, o);
        se += (f - y) * (f - y);
        sy += y * y;
    }
    return sqrt(se / sy);
}

static int cache2_mode(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: bench_chain --cache2 INTERP DIR [N:RES ...]\n");
        return 2;
    }
    setvbuf(stdout, NULL, _IOLBF, 0); /* progress line by line */
    gn_err e;
    gn_err_clear(&e);
    gn_repr ip;
    memset(&ip, 0, sizeof ip);
    truth_model tm;
    memset(&tm, 0, sizeof tm);
    gn_truth t1 = {0}, t2 = {0};
    char tp[4096];
    snprintf(tp, sizeof tp, "%s/truth.txt", argv[3]);
    if (gn_interp_load(argv[2], &ip.ip, &e) || gn_truth_load(tp, &t1, &e) ||
        load_params(argv[3], &tm)) {
        fprintf(stderr, "bench_chain: %s\n", e.msg[0] ? e.msg : "cannot read params.json");
        return 1;
    }
    ip.kind = GN_REPR_INTERP;
    ip.parts = gn_interp_parts(ip.ip);
    ip.isotropic = gn_interp_symmetry(ip.ip) == GN_SYM_ISO;
    /* the measured incidences from truth.txt; unmeasured ones between them as main does */
    double mti[64], mpi[64], uti[64], upi[64], thmax = 0;
    int nm = 0, nu = 0;
    for (size_t k = 0; k < t1.n; k++) {
        int seen = 0;
        for (int q = 0; q < nm; q++)
            seen |= mti[q] == t1.v[5 * k] && mpi[q] == t1.v[5 * k + 1];
        if (!seen && nm < 64)
            mti[nm] = t1.v[5 * k], mpi[nm++] = t1.v[5 * k + 1];
    }
    for (int k = 0; k < nm; k++)
        thmax = fmax(thmax, mti[k]);
    for (int k = 0; k < nm; k++)
        if (mti[k] + 7.5 < thmax + 1e-9)
            uti[nu] = mti[k] + 7.5, upi[nu++] = mpi[k] + (mti[k] > 0 ? 17 : 0);
    unmeasured_truth(&tm, uti, upi, nu, 0, &t2);
    gn_bsdf_src src;
    gn_repr_src(&ip, 0, &src);
    printf("%s: %s, %d measured incidences, %zu truth points, %zu unmeasured-θi points\n",
           argv[2], gn_symmetry_name(gn_interp_symmetry(ip.ip)), nm, t1.n, t2.n);
    int full = argc <= 4; /* any N:RES without a suffix: score the interpolant too */
    for (int k = 4; k < argc; k++)
        full |= strchr(strchr(argv[k], ':') ? strchr(argv[k], ':') + 1 : argv[k], ':') == NULL;
    if (full)
        score("interpolant", &src, ip.parts & (1u << GN_PART_RF), &t1, &t2, 0);
    const char *def[] = {"32:128"};
    int nconf = argc > 4 ? argc - 4 : 1;
    for (int k = 0; k < nconf; k++) {
        const char *cf = argc > 4 ? argv[4 + k] : def[0];
        int n = 0, res = 0;
        if (sscanf(cf, "%d:%d", &n, &res) != 2) {
            fprintf(stderr, "bench_chain: %s: N:RES\n", cf);
            return 2;
        }
        int timing = strstr(cf, ":t") != NULL, adv_only = timing || strstr(cf, ":a") != NULL;
        for (int plain = 0; plain < 2 - adv_only; plain++) {
            double w0 = now(), c0 = cpu_s();
            gn_src_cache2 *c = NULL;
            if (gn_src_cache2_new(&src, n, res, 1u, plain ? GN_SC2_PLAIN : 0, 2, &c, &e)) {
                fprintf(stderr, "bench_chain: %s\n", e.msg);
                return 1;
            }
            double w1 = now() - w0, c1 = cpu_s() - c0;
            gn_bsdf_src cs;
            gn_src_cache2_src(c, &cs);
            uint64_t s = 77;
            double rn = timing ? NAN : cache2_vs_interp(&cs, &src, n, 1, &s);
            double rb = timing ? NAN : cache2_vs_interp(&cs, &src, n, 0, &s);
            /* cost of one reflection evaluation */
            double e0 = now(), acc = 0;
            for (int q = 0; q < 200000; q++) {
                double ph = q * 0.001, i[3] = {0.3 * cos(ph), 0.3 * sin(ph), sqrt(1 - 0.09)};
                double o[3] = {0.5 * sin(ph * 3), 0.5 * cos(ph * 7), sqrt(1 - 0.25)};
                acc += cs.eval(cs.ctx, i, o);
            }
            double ns = (now() - e0) / 200000 * 1e9;
            printf("cache2 %d:%d %s: build %.2f s wall, %.2f s CPU (2 threads), %.1f MB, "
                   "eval %.0f ns; vs interpolant rel RMS at nodes %.4f, between %.4f%s\n",
                   n, res, plain ? "plain" : "advected", w1, c1,
                   (double)gn_src_cache2_bytes(c) / 1048576.0, ns, rn, rb, acc < 0 ? "!" : "");
            char w[64];
            snprintf(w, sizeof w, "cache2 %d:%d %s", n, res, plain ? "plain" : "advected");
            if (!timing)
                score(w, &cs, ip.parts & (1u << GN_PART_RF), &t1, &t2, 0);
            gn_src_cache2_free(c);
        }
    }
    printf("peak RSS %ld MB\n", rss_mb());
    gn_repr_close(&ip);
    gn_truth_free(&t1);
    gn_truth_free(&t2);
    return 0;
}

/* The samples of d that the interpolation uses (not held out), one Mountain file per group,
 * DIR/r_TT_PPP.txt (BSDF, CIE-Y). 0, or 1 with the reason printed. */
static int dump_mountain(const gn_fit_data *d, const char *dir)
{
    for (size_t g = 0; g < d->ngroups; g++) {
        const gn_fit_group *gr = &d->groups[g];
        char path[4096], ang[64], th[32], ph[32];
        snprintf(path, sizeof path, "%s/%c_%02.0f_%03.0f.txt", dir, gr->hemisphere, gr->theta_i,
                 gr->phi_i);
        snprintf(ang, sizeof ang, "%g\t%g", gr->theta_i, gr->phi_i);
        snprintf(th, sizeof th, "%g", gr->theta_i);
        snprintf(ph, sizeof ph, "%g", gr->phi_i);
        gn_pab_key keys[] = {{"sample_name", "\"two_lobe\""},
                             {"format:", "theta phi BSDF"},
                             {"incident_angle", ang},
                             {"intheta", th},
                             {"inphi", ph},
                             {"upphi", "0"},
                             {"colorimetry:", "CIE-Y"}};
        gn_pab_writer *w = NULL;
        gn_err e;
        gn_err_clear(&e);
        int rc = gn_pab_writer_open(&w, path, keys, sizeof keys / sizeof *keys, 1, &e);
        for (size_t k = 0; !rc && k < d->n; k++) {
            const gn_fit_sample *sm = &d->s[k];
            if (sm->group != (int32_t)g || sm->held)
                continue;
            gn_pab_sample ps = {0, 0, {sm->y, 0, 0}, 0};
            gn_dir_to_pab(sm->o, &ps.theta, &ps.phi);
            rc = gn_pab_writer_put(w, &ps, &e);
        }
        if (gn_pab_writer_close(w, &e) || rc) {
            fprintf(stderr, "bench_chain: %s\n", e.msg);
            return 1;
        }
    }
    return 0;
}

/* bench_chain DIR --score FILE ...: each file read as gonio eval reads it and scored as
 * tree() scores the chooser's XML. 0, or 1 when a file cannot be read. */
static int score_files(int n, char **files, const gn_truth *t1, const gn_truth *t2,
                       const truth_model *tm, int transmits, double thmax)
{
    for (int k = 0; k < n; k++) {
        gn_err e;
        gn_err_clear(&e);
        gn_repr r;
        if (gn_repr_open(files[k], &r, &e)) {
            fprintf(stderr, "bench_chain: %s\n", e.msg);
            return 1;
        }
        gn_bsdf_src s;
        gn_repr_src(&r, 0, &s);
        printf("%s:\n", files[k]);
        score("file", &s, r.parts, t1, t2, 1);
        breakdown("file", &s, t1);
        albedo("file", &s, tm, transmits, thmax);
        gn_repr_close(&r);
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--cache2"))
        return cache2_mode(argc, argv);
    if (argc < 2) {
        fprintf(stderr, "usage: bench_chain DIR [K ...] | bench_chain DIR --score FILE ... | "
                        "bench_chain --two-lobe [K ...]\n");
        return 2;
    }
    gn_err e;
    gn_err_clear(&e);
    const char *dir = argv[1];
    int two = strcmp(dir, "--two-lobe") == 0;
    truth_model tm;
    memset(&tm, 0, sizeof tm);
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_truth t1 = {0}, t2 = {0};
    double t0 = now();
    double mti[32], mpi[32];
    int nm = 0, transmits = 0;
    if (two) {
        gn_walter_params a = {GN_MODEL_WALTER, 0.03, 0.5, 0.04, 0.05, 0.05, 0.05, 0, 0.04, 0.15, 1, 1.5, 0};
        gn_walter_params b = a;
        b.kd = 0, b.ksr = 0.5, b.alpha_r = b.alpha_rx = b.alpha_ry = 0.3;
        gn_walter_init(&tm.m[0], &a, &e);
        gn_walter_init(&tm.m[1], &b, &e);
        tm.n = 2;
        static const double ti[] = {0, 15, 30, 45, 60, 75};
        gn_fit_synth_spec sp = {ti, NULL, 6, 20000, 20000, 12, 6.5, 85, 0.01, 1e-4, 0, 7};
        gn_fit_data d2;
        gn_fit_data_init(&d2);
        if (gn_fit_synth(&d, &tm.m[0], &sp, &e) || gn_fit_synth(&d2, &tm.m[1], &sp, &e) ||
            d.n != d2.n) {
            fprintf(stderr, "bench_chain: synth: %s\n", e.msg);
            return 1;
        }
        for (size_t k = 0; k < d.n; k++) {
            if (memcmp(d.s[k].o, d2.s[k].o, sizeof d.s[k].o)) {
                fprintf(stderr, "bench_chain: synth directions differ\n");
                return 1;
            }
            d.s[k].y += d2.s[k].y;
        }
        gn_fit_data_free(&d2);
        for (int k = 0; k < 6; k++)
            mti[nm] = ti[k], mpi[nm++] = 0;
        if (getenv("BENCH_CHAIN_DUMP") && dump_mountain(&d, getenv("BENCH_CHAIN_DUMP")))
            return 1;
        printf("two-lobe material: GGX alpha 0.05 (ks 0.5) + GGX alpha 0.3 (ks 0.5) + Lambert 0.03, "
               "%zu samples\n", d.n);
    } else {
        DIR *dp = opendir(dir);
        if (!dp || load_params(dir, &tm)) {
            fprintf(stderr, "bench_chain: %s: cannot open the set or its params.json\n", dir);
            return 1;
        }
        char *names[256];
        int n = 0;
        struct dirent *de;
        while ((de = readdir(dp)) && n < 256) {
            size_t l = strlen(de->d_name);
            if ((de->d_name[0] == 'r' || de->d_name[0] == 't') && de->d_name[1] == '_' && l > 4 &&
                !strcmp(de->d_name + l - 4, ".txt"))
                names[n++] = strdup(de->d_name);
        }
        closedir(dp);
        qsort(names, (size_t)n, sizeof *names, cmp_str);
        for (int k = 0; k < n; k++) {
            char path[4096];
            snprintf(path, sizeof path, "%s/%s", dir, names[k]);
            if (gn_fit_data_load_pab(&d, path, &e)) {
                fprintf(stderr, "bench_chain: %s\n", e.msg);
                return 1;
            }
            free(names[k]);
        }
        char tp[4096];
        snprintf(tp, sizeof tp, "%s/truth.txt", dir);
        if (gn_truth_load(tp, &t1, &e)) {
            fprintf(stderr, "bench_chain: %s\n", e.msg);
            return 1;
        }
        for (size_t g = 0; g < d.ngroups; g++) {
            int seen = 0;
            for (int k = 0; k < nm; k++)
                seen |= mti[k] == d.groups[g].theta_i && mpi[k] == d.groups[g].phi_i;
            if (!seen && nm < 32)
                mti[nm] = d.groups[g].theta_i, mpi[nm++] = d.groups[g].phi_i;
            transmits |= d.groups[g].hemisphere == 't';
        }
        printf("%s: %zu samples in %zu groups\n", dir, d.n, d.ngroups);
    }
    for (size_t g = 0; g < d.ngroups; g++)
        transmits |= d.groups[g].hemisphere == 't';
    double thmax = 0;
    for (int k = 0; k < nm; k++)
        thmax = fmax(thmax, mti[k]);
    /* unmeasured incidences: midway between measured θ, at φ between measured φ (aniso) */
    double uti[64], upi[64];
    int nu = 0;
    for (int k = 0; k < nm && nu < 64; k++)
        if (mti[k] + 7.5 < thmax + 1e-9)
            uti[nu] = mti[k] + 7.5 + (mti[k] == 0 ? 0 : 0), upi[nu++] = mpi[k] + (mti[k] > 0 ? 17 : 0);
    unmeasured_truth(&tm, uti, upi, nu, transmits, &t2);
    if (gn_fit_data_weights(&d, 8, &e)) {
        fprintf(stderr, "bench_chain: %s\n", e.msg);
        return 1;
    }
    double t_load = now() - t0;
    printf("load + weights %.2f s\n", t_load);
    if (two) {
        gn_truth_free(&t1);
        /* measured-incidence truth for the synthetic set: the model at its held-out split */
        unmeasured_truth(&tm, mti, mpi, nm, 0, &t1);
    }
    if (argc > 2 && !strcmp(argv[2], "--score"))
        return score_files(argc - 3, argv + 3, &t1, &t2, &tm, transmits, thmax);

    gn_interp_opts io;
    gn_interp_opts_default(&io);
    gn_interp_stats st;
    gn_repr ip;
    memset(&ip, 0, sizeof ip);
    t0 = now();
    if (gn_interp_build(&d, &io, &ip.ip, &st, &e)) {
        fprintf(stderr, "bench_chain: interp: %s\n", e.msg);
        return 1;
    }
    double t_ip = now() - t0;
    ip.kind = GN_REPR_INTERP;
    ip.parts = gn_interp_parts(ip.ip);
    ip.isotropic = gn_interp_symmetry(ip.ip) == GN_SYM_ISO;
    printf("interpolation: %.2f s (lobes %.2f, mesh %.2f, plans %.2f), peak RSS %ld MB, %zu lobes, "
           "%zu incident, symmetry %s, %zu triangles\n",
           t_ip, st.seconds_lobes, st.seconds_mesh, st.seconds_plans, rss_mb(), st.nlobes,
           st.nincident, gn_symmetry_name(st.symmetry), st.ntriangles);
    for (int k = 0; k < st.nnotes; k++)
        printf("  note: %s\n", st.notes[k]);
    gn_bsdf_src src;
    gn_repr_src(&ip, 0, &src);
    score("interpolant", &src, ip.parts, &t1, &t2, 0);
    breakdown("interpolant", &src, &t1);
    albedo("interpolant", &src, &tm, transmits, thmax);

    int rank = ip.isotropic ? 3 : 4;
    if (tree(&ip, rank, 0, "bench_chain.xml", &t1, &t2, &tm, transmits, thmax))
        return 1;
    for (int k = 2; k < argc; k++)
        if (tree(&ip, rank, atoi(argv[k]), "bench_chain.xml", &t1, &t2, &tm, transmits, thmax))
            return 1;
    gn_repr_close(&ip);
    gn_truth_free(&t1);
    gn_truth_free(&t2);
    gn_fit_data_free(&d);
    return 0;
}
