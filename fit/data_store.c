/* data_store.c — samples in from a session database: the normalised primary streams of a
 * run (BSDF/BRDF/BTDF as they are, DSF divided by |cos θo|); raw, dark, reference and
 * monitor streams are not fitted; samples with a flag in the skip mask (saturated, first
 * after a resume, incomplete step by default) are counted, not fitted. The database is
 * opened read-only. */
#include "internal.h"
#include "store.h"

#include <stdlib.h>
#include <string.h>

typedef struct stream_ref {
    int64_t id;
    int gid;
    gn_fit_quantity q;
} stream_ref;

typedef struct collect {
    gn_fit_data *d;
    stream_ref *v;
    size_t n, cap;
    gn_err *e;
} collect;

static int on_stream(void *ctx, const gn_stream_info *si)
{
    collect *c = ctx;
    if (strcmp(si->kind, "primary") != 0 || !si->normalised || !si->hemisphere ||
        strcmp(si->quantity, "raw") == 0)
        return 0;
    if (c->n == c->cap) {
        size_t cap = c->cap ? 2 * c->cap : 16;
        stream_ref *v = realloc(c->v, cap * sizeof *v);
        if (!v)
            return gn_err_set(c->e, GN_ENOMEM, "fit: out of memory");
        c->v = v;
        c->cap = cap;
    }
    stream_ref *r = &c->v[c->n];
    r->id = si->id;
    r->q = strcmp(si->quantity, "DSF") == 0 ? GN_FIT_DSF : GN_FIT_BSDF;
    int rc = gn_fit_data_group(c->d, si->theta_i, si->phi_i, si->hemisphere, &r->gid, c->e);
    if (rc)
        return rc;
    c->n++;
    return 0;
}

typedef struct adder {
    gn_fit_data *d;
    const stream_ref *r;
    unsigned skip;
    gn_err *e;
} adder;

static int on_sample(void *ctx, const gn_sample *smp)
{
    adder *a = ctx;
    if (smp->flags & a->skip) {
        a->d->dropped_flagged++;
        return 0;
    }
    return gn_fit_data_add(a->d, a->r->gid, smp->theta, smp->phi, smp->v[0], a->r->q, a->e);
}

int gn_fit_data_load_store(gn_fit_data *d, const char *db_path, int64_t run, gn_err *e)
{
    return gn_fit_data_load_store_flags(d, db_path, run, GN_FIT_SKIP_FLAGS, e);
}

int gn_fit_data_load_store_flags(gn_fit_data *d, const char *db_path, int64_t run,
                                 unsigned skip_flags, gn_err *e)
{
    gn_store *s = NULL;
    collect c = {d, NULL, 0, 0, e};
    gn_run_info ri;
    int rc = gn_store_open(&s, db_path, GN_STORE_RDONLY, e);
    if (!rc)
        rc = gn_store_run_get(s, run, &ri, e);
    if (!rc)
        rc = gn_store_streams(s, run, on_stream, &c, e);
    if (!rc && c.n == 0)
        rc = gn_err_set(e, GN_ENOTFOUND, "%s: run %lld has no normalised primary streams",
                        db_path, (long long)run);
    for (size_t k = 0; k < c.n && !rc; k++) {
        adder a = {d, &c.v[k], skip_flags, e};
        rc = gn_store_samples(s, c.v[k].id, on_sample, &a, e);
    }
    free(c.v);
    gn_store_close(s);
    return rc;
}
