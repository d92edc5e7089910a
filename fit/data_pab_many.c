/* data_pab_many.c — many Mountain files in at once: each file is parsed on one of a few
 * threads into its own gn_fit_data (one group) and, while it is hot, weighed there; the
 * parts are then appended in the files' order, so groups, samples, values and counters
 * are bitwise those of gn_fit_data_load_pab called on each file in turn followed by
 * gn_fit_data_weights. The parse and the k-d trees of the weights then share the cores
 * instead of the parse running alone on one (issue 10 §5, load + build ≤ 1 s). */
#include "internal.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* One file's result: its own data set and error. */
typedef struct part {
    gn_fit_data d;
    gn_err e;
    int rc, done;
} part;

typedef struct mjob {
    const char *const *files;
    part *parts;
    int n, next, k;
    int first_fail; /* lowest failing file index so far (n: none) */
    pthread_mutex_t mu;
} mjob;

static void *mworker(void *arg)
{
    mjob *j = arg;
    for (;;) {
        pthread_mutex_lock(&j->mu);
        int f = j->next++;
        /* files after a failed one are never needed: the first failure in order wins */
        int stop = f >= j->n || f > j->first_fail;
        pthread_mutex_unlock(&j->mu);
        if (stop)
            return NULL;
        part *p = &j->parts[f];
        p->rc = gn_fit_data_load_pab(&p->d, j->files[f], &p->e);
        if (!p->rc && j->k > 0)
            p->rc = gn_fit_data_weights_threads(&p->d, j->k, 1, &p->e);
        pthread_mutex_lock(&j->mu);
        p->done = 1;
        if (p->rc && f < j->first_fail)
            j->first_fail = f;
        pthread_mutex_unlock(&j->mu);
    }
}

/* Append part p to d: its group (merged with an equal one, as gn_fit_data_group does),
 * its samples with group and nearest-neighbour indices moved, its counters. */
static int append(gn_fit_data *d, const gn_fit_data *p, gn_err *e)
{
    d->dropped_nonfinite += p->dropped_nonfinite;
    d->dropped_side += p->dropped_side;
    d->negatives += p->negatives;
    int map[1] = {-1};
    for (size_t g = 0; g < p->ngroups && g < 1; g++) {
        const gn_fit_group *pg = &p->groups[g];
        int rc = gn_fit_data_group(d, pg->theta_i, pg->phi_i, pg->hemisphere, &map[g], e);
        if (rc)
            return rc;
        d->groups[map[g]].n += pg->n;
    }
    if (p->n == 0)
        return 0;
    if (d->n + p->n > d->cap) {
        size_t cap = d->cap ? d->cap : 4096;
        while (cap < d->n + p->n)
            cap *= 2;
        gn_fit_sample *s = realloc(d->s, cap * sizeof *s);
        if (!s)
            return gn_err_set(e, GN_ENOMEM, "fit: out of memory (%zu samples)", cap);
        d->s = s;
        d->cap = cap;
    }
    gn_fit_sample *x = d->s + d->n;
    memcpy(x, p->s, p->n * sizeof *x);
    for (size_t j = 0; j < p->n; j++) {
        x[j].group = map[0];
        if (x[j].nn >= 0)
            x[j].nn += (int32_t)d->n;
    }
    d->n += p->n;
    return 0;
}

int gn_fit_data_load_pab_files(gn_fit_data *d, const char *const *files, int nfiles,
                               int nthreads, int k, int *weighted, gn_err *e)
{
    if (weighted)
        *weighted = 0;
    if (nfiles <= 0)
        return 0;
    /* weights per file are those of the whole set only if nothing else shares a group:
     * d must be empty (checked here) and no two files may share one (checked at the end) */
    int weigh = weighted && k > 0 && d->n == 0 && d->ngroups == 0;
    part *parts = calloc((size_t)nfiles, sizeof *parts);
    if (!parts)
        return gn_err_set(e, GN_ENOMEM, "fit: out of memory (%d files)", nfiles);
    for (int f = 0; f < nfiles; f++) {
        gn_fit_data_init(&parts[f].d);
        gn_err_clear(&parts[f].e);
    }
    mjob j = {files, parts, nfiles, 0, weigh ? k : 0, nfiles, PTHREAD_MUTEX_INITIALIZER};
    if (nthreads <= 0) {
        long nc = sysconf(_SC_NPROCESSORS_ONLN);
        nthreads = nc > 0 ? (int)nc : 1;
    }
    if (nthreads > 8)
        nthreads = 8;
    if (nthreads > nfiles)
        nthreads = nfiles;
    pthread_t th[8];
    int started = 0;
    for (int t = 0; t < nthreads - 1; t++)
        if (pthread_create(&th[started], NULL, mworker, &j) == 0)
            started++;
    mworker(&j);
    for (int t = 0; t < started; t++)
        pthread_join(th[t], NULL);
    pthread_mutex_destroy(&j.mu);
    int rc = 0;
    /* room for every part at once: one copy of each sample, no regrowth */
    size_t need = d->n;
    for (int f = 0; f < nfiles; f++)
        need += parts[f].done && !parts[f].rc ? parts[f].d.n : 0;
    if (need > d->cap) {
        gn_fit_sample *s = realloc(d->s, need * sizeof *s);
        if (!s)
            rc = gn_err_set(e, GN_ENOMEM, "fit: out of memory (%zu samples)", need);
        else
            d->s = s, d->cap = need;
    }
    for (int f = 0; f < nfiles && !rc; f++) {
        part *p = &parts[f];
        if (p->rc) {
            rc = p->rc;
            gn_err_set(e, rc, "%s", p->e.msg);
        } else if (p->done) {
            rc = append(d, &p->d, e);
        }
    }
    if (!rc && weigh) {
        /* one part per group: no group gathered more than one file */
        size_t ng = 0;
        for (int f = 0; f < nfiles; f++)
            ng += parts[f].d.ngroups;
        *weighted = ng == d->ngroups;
        if (!*weighted)
            for (size_t s = 0; s < d->n; s++)
                d->s[s].w = 1.0, d->s[s].nn = -1;
    }
    for (int f = 0; f < nfiles; f++)
        gn_fit_data_free(&parts[f].d);
    free(parts);
    return rc;
}
