/* plan_dup.c — a plan that names one incident direction twice would measure it twice
 * without a word: refuse it, naming both JSON paths. Decision: two directions are the
 * same when θi and φi (modulo 360) round to the same micro-degree; at normal incidence
 * (θi 0 or 180) φi does not matter for an isotropic sample, as the grid defaults assume
 * (for the other symmetries the sample's in-plane rotation still changes what is
 * reachable, so φi there is kept). Sorting makes it O(n log n) for large grids. */
#include "daemon_int.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

typedef struct dir_key {
    long long th, ph; /* micro-degrees */
    size_t idx;       /* plan order */
} dir_key;

static int cmp_key(const void *a, const void *b)
{
    const dir_key *x = a, *y = b;
    if (x->th != y->th)
        return x->th < y->th ? -1 : 1;
    if (x->ph != y->ph)
        return x->ph < y->ph ? -1 : 1;
    return x->idx < y->idx ? -1 : x->idx > y->idx;
}

int gn_plan_check_duplicates(const gn_plan *p, gn_jv *v)
{
    size_t n = p->nincident;
    if (n < 2)
        return 0;
    dir_key *k = malloc(n * sizeof *k);
    if (!k)
        return gn_err_set(v->e, GN_ENOMEM, "%s: out of memory", v->name);
    const long long turn = 360000000LL;
    for (size_t i = 0; i < n; i++) {
        double th = p->incident[i][0], ph = fmod(p->incident[i][1], 360.0);
        k[i].th = llround(th * 1e6);
        k[i].ph = llround(ph * 1e6) % turn;
        if (k[i].ph < 0)
            k[i].ph += turn;
        if (p->symmetry == GN_SYM_ISOTROPIC && (k[i].th == 0 || k[i].th == 180000000LL))
            k[i].ph = 0;
        k[i].idx = i;
    }
    qsort(k, n, sizeof *k, cmp_key);
    /* In a run of equal keys every later entry repeats the run's first (lowest index);
     * report the repeat that comes first in the plan. */
    size_t later = SIZE_MAX, first = 0, run0 = 0;
    for (size_t i = 1; i < n; i++) {
        if (k[i].th != k[run0].th || k[i].ph != k[run0].ph) {
            run0 = i;
            continue;
        }
        if (k[i].idx < later) {
            later = k[i].idx;
            first = k[run0].idx;
        }
    }
    free(k);
    if (later == SIZE_MAX)
        return 0;
    return gn_jv_fail(v, p->incident_path[later], "duplicates %s (the same incident direction)",
                      p->incident_path[first]);
}
