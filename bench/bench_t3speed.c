/* bench_t3speed.c — where the time of `gonio ttree INTERP --max-bytes B` (TT3 rf + tf of an
 * isotropic interpolant, side by side) goes: the slice cache's build, then each part's
 * phases (gn_ttree_stats t_*), with wall and CPU (user + sys, the whole process) seconds.
 * Usage: bench_t3speed INTERP [MAX_BYTES (440000)] [THREADS (2)]. */
#include "bsdf.h"
#include "post.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_t3speed INTERP [MAX_BYTES] [THREADS]\n");
        return 2;
    }
    size_t maxb = argc > 2 ? (size_t)atoll(argv[2]) : 440000;
    int th = argc > 3 ? atoi(argv[3]) : 2;
    gn_err e;
    gn_err_clear(&e);
    gn_repr r;
    memset(&r, 0, sizeof r);
    if (gn_repr_open(argv[1], &r, &e)) {
        fprintf(stderr, "bench_t3speed: %s\n", e.msg);
        return 1;
    }
    gn_bsdf_src src;
    gn_repr_src(&r, 90, &src);
    double w0 = wall(), c0 = cpu();
    gn_src_cache *cache = NULL;
    if (gn_src_cache_new(&src, 1.0, 256, 1u, th, &cache, &e)) {
        fprintf(stderr, "bench_t3speed: %s\n", e.msg);
        gn_repr_close(&r);
        return 1;
    }
    gn_src_cache_src(cache, &src);
    double w1 = wall(), c1 = cpu();
    gn_ttree t[2];
    gn_ttree *tp[2] = {&t[0], &t[1]};
    gn_part parts[2] = {GN_PART_RF, GN_PART_TF};
    gn_ttree_opts o[2];
    gn_ttree_stats st[2];
    for (int k = 0; k < 2; k++) {
        gn_ttree_init(&t[k], 3);
        gn_ttree_opts_default(&o[k]);
        o[k].rank = 3;
        o[k].max_bytes = maxb;
        o[k].nthreads = th;
        o[k].src_reciprocal = 1;
    }
    int rc = gn_ttree_build_parts(2, tp, parts, &src, o, st, th != 1, &e);
    double w2 = wall(), c2 = cpu();
    if (rc) {
        fprintf(stderr, "bench_t3speed: %s\n", e.msg);
    } else {
        printf("bench_t3speed: %s, max %zu B, %d threads\n", argv[1], maxb, th);
        printf("  cache   wall %.2f s cpu %.2f s\n", w1 - w0, c1 - c0);
        printf("  trees   wall %.2f s cpu %.2f s\n", w2 - w1, c2 - c1);
        printf("  total   wall %.2f s cpu %.2f s (gonio ttree's wall_s)\n", w2 - w0, c2 - c0);
        for (int k = 0; k < 2; k++) {
            const gn_ttree_stats *s = &st[k];
            printf("  %s: %.2f s, %zu B, tol %.5g, est %.4f; pre %.2f holdout %.2f master %.2f "
                   "refine %.2f (%d) choose %.2f (%d prunes, %d scores) pack %.2f score %.2f; "
                   "%zu master nodes\n",
                   k ? "tf" : "rf", s->seconds, s->text_bytes, s->tolerance, s->est_rel_rms,
                   s->t_pre, s->t_holdout, s->t_master, s->t_refine, s->refines, s->t_choose,
                   s->prunes, s->scores, s->t_pack, s->t_score, s->master_nodes);
        }
    }
    for (int k = 0; k < 2; k++)
        gn_ttree_free(&t[k]);
    gn_src_cache_free(cache);
    gn_repr_close(&r);
    return rc ? 1 : 0;
}
