/* albedo_many.c — gn_src_albedo for a list of (source, incident direction) jobs on
 * threads: `gonio ttree` reports R(θi)/T(θi) of its source and of the written XML at seven
 * incidences, each a 2·n² quadrature; the jobs are independent, so they share the cores. */
#include "internal.h"

#include <stdatomic.h>

typedef struct job {
    int n, quad;
    const gn_bsdf_src *const *srcs;
    const double (*dirs)[3];
    double *R, *T;
    atomic_int next;
} job;

static void *worker(void *p)
{
    job *j = p;
    for (;;) {
        int k = atomic_fetch_add(&j->next, 1);
        if (k >= j->n)
            return NULL;
        gn_src_albedo(j->srcs[k], j->dirs[k], j->quad, &j->R[k], &j->T[k]);
    }
}

void gn_src_albedo_many(int n, const gn_bsdf_src *const *srcs, const double (*dirs)[3], int quad,
                        int nthreads, double *R, double *T)
{
    job j = {.n = n, .quad = quad, .srcs = srcs, .dirs = dirs, .R = R, .T = T};
    atomic_init(&j.next, 0);
    if (nthreads <= 0)
        nthreads = 2;
    gn_post_team(nthreads < n ? nthreads : n, worker, &j);
}
