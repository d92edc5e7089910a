/* ttree_many.c — gn_ttree_build_parts: the components of one XML (rf and tf, say) built at
 * the same time, one thread each. Each build already spreads its master tree over
 * threads, but its choice of tolerance (pruning, scoring) and packing run on one; two
 * builds side by side fill those gaps. The trees are those of the single calls. */
#include "internal.h"

#include <pthread.h>
#include <string.h>

typedef struct job {
    gn_ttree *t;
    gn_part part;
    const gn_bsdf_src *src;
    const gn_ttree_opts *o;
    gn_ttree_stats *st;
    gn_err e;
    int rc;
} job;

static void *run(void *p)
{
    job *j = p;
    gn_err_clear(&j->e);
    j->rc = gn_ttree_build(j->t, j->part, j->src, j->o, j->st, &j->e);
    return NULL;
}

int gn_ttree_build_parts(int n, gn_ttree *const *t, const gn_part *parts, const gn_bsdf_src *src,
                         const gn_ttree_opts *o, gn_ttree_stats *st, int concurrent, gn_err *e)
{
    if (n <= 0 || n > 4)
        return gn_err_set(e, GN_EINVAL, "ttree: %d components (1 … 4)", n);
    job j[4];
    pthread_t th[4];
    int started[4] = {0};
    for (int k = 0; k < n; k++)
        j[k] = (job){.t = t[k], .part = parts[k], .src = src, .o = &o[k], .st = st ? &st[k] : NULL};
    for (int k = 1; k < n; k++)
        started[k] = concurrent && pthread_create(&th[k], NULL, run, &j[k]) == 0;
    run(&j[0]);
    for (int k = 1; k < n; k++) {
        if (started[k])
            pthread_join(th[k], NULL);
        else
            run(&j[k]); /* not concurrent, or no thread to be had */
    }
    for (int k = 0; k < n; k++)
        if (j[k].rc) {
            gn_err_set(e, j[k].rc, "%s", j[k].e.msg);
            return j[k].rc;
        }
    return 0;
}
