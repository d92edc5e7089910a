/* compile_scans.c — building a program's scans, the bulk of a compile, on a few threads.
 * Every scan depends only on its incident direction, hemisphere, the plan's scan pattern
 * and the instrument, and is written to its own slot: the program is the same bit for bit
 * whatever the number of threads or the order they finish in. */
#include "daemon_int.h"

#include <pthread.h>
#include <string.h>

typedef struct build_job {
    gn_program *g;
    const gn_plan *p;
    const gn_instr_model *c;
    const gn_scan_pattern *pat;
    size_t next, to; /* next scan to hand out, end of the range */
    size_t fail_at;  /* lowest failing scan index (to when none) */
    int fail_rc;
    gn_err fail_err;
    pthread_mutex_t mu;
} build_job;

static void *worker(void *arg)
{
    build_job *j = arg;
    for (;;) {
        pthread_mutex_lock(&j->mu);
        size_t q = j->next < j->to ? j->next++ : j->to;
        pthread_mutex_unlock(&j->mu);
        if (q == j->to)
            return NULL;
        gn_prog_scan *ps = &j->g->scan[q];
        const double *dir = j->p->incident[ps->incident];
        gn_err e;
        gn_err_clear(&e);
        int rc = gn_scan_build_from(&ps->scan, j->pat, &j->p->scan, j->c, dir[0], dir[1],
                                    ps->hemisphere, &e);
        if (rc) {
            gn_scan_free(&ps->scan);
            pthread_mutex_lock(&j->mu);
            if (q < j->fail_at)
                j->fail_at = q, j->fail_rc = rc, j->fail_err = e;
            pthread_mutex_unlock(&j->mu);
        }
    }
}

int gn_compile_build_scans(gn_program *g, size_t from, size_t to, const gn_plan *p,
                           const gn_instr_model *c, const gn_scan_pattern *pat, gn_err *e)
{
    build_job j = {.g = g, .p = p, .c = c, .pat = pat, .next = from, .to = to, .fail_at = to};
    gn_err_clear(&j.fail_err);
    pthread_mutex_init(&j.mu, NULL);
    pthread_t th[GN_COMPILE_THREADS];
    int started = 0;
    for (int k = 1; k < GN_COMPILE_THREADS && (size_t)k < to - from; k++) {
        if (pthread_create(&th[started], NULL, worker, &j))
            break; /* fewer threads: the same result, later */
        started++;
    }
    worker(&j);
    for (int k = 0; k < started; k++)
        pthread_join(th[k], NULL);
    pthread_mutex_destroy(&j.mu);
    if (j.fail_at < to) {
        gn_err_set(e, j.fail_rc, "%s", j.fail_err.msg);
        return j.fail_rc;
    }
    return 0;
}
