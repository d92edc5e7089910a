/* stage_normalise.c — the normalise stage of `gonio process`: gn_normalise on the run's
 * raw streams. Its input hash covers what the normaliser reads — every stream the
 * normaliser did not write (ids, kinds, directions, per-stream sample counts and highest
 * sample ids), run.meta's "instrument" part and the normaliser's version — and its output
 * hash the normalised streams it left, so a deleted or replaced normalised stream reruns
 * it. A run without raw primary streams but with normalised ones (an import of BSDF
 * files) does not need it. */
#include "stage.h"

#include <stdlib.h>
#include <string.h>

/* Bump when the normaliser's results change for the same input. */
#define NORMALISE_VERSION "normalise/1"

static int is_norm_out(const gn_stream_info *si)
{
    return si->source && strcmp(si->source, "normalise") == 0;
}

static int is_input(const gn_stream_info *si)
{
    return !is_norm_out(si);
}

static int is_raw_primary(const gn_stream_info *si)
{
    return strcmp(si->kind, "primary") == 0 && !si->normalised && si->hemisphere &&
           strcmp(si->quantity, "raw") == 0;
}


typedef struct counter {
    int (*keep)(const gn_stream_info *si);
    int n;
} counter;

static int on_count(void *ctx, const gn_stream_info *si)
{
    counter *k = ctx;
    k->n += k->keep(si);
    return 0;
}

static int count_streams(proc_ctx *c, int (*keep)(const gn_stream_info *si), int *n, gn_err *e)
{
    counter k = {keep, 0};
    int rc = gn_store_streams(c->s, c->run, on_count, &k, e);
    *n = k.n;
    return rc;
}

/* run.meta's "instrument" object in canonical form (sorted keys), or NULL. */
static char *instrument_meta(proc_ctx *c, gn_err *e, int *rc)
{
    char *meta = NULL;
    *rc = gn_store_run_meta(c->s, c->run, &meta, e);
    if (*rc || !meta)
        return NULL;
    json_error_t je;
    json_t *root = json_loads(meta, 0, &je);
    free(meta);
    json_t *ins = json_object_get(root, "instrument");
    char *txt = ins ? json_dumps(ins, JSON_COMPACT | JSON_SORT_KEYS | JSON_ENCODE_ANY) : NULL;
    json_decref(root);
    return txt;
}

int proc_normalise_hash(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e)
{
    int nraw = 0, nfit = 0;
    int rc = count_streams(c, is_raw_primary, &nraw, e);
    if (!rc && nraw == 0)
        rc = count_streams(c, proc_is_fittable, &nfit, e);
    if (rc)
        return rc;
    if (nraw == 0 && strcmp(c->ri.origin, "goniod") != 0) {
        if (nfit == 0)
            return gn_err_set(e, GN_ENOTFOUND,
                              "run %lld: not a goniod capture (origin %s) and no normalised "
                              "streams to fit",
                              (long long)c->run, c->ri.origin);
        snprintf(note, nnote, "not needed: already normalised (origin %s)", c->ri.origin);
        return GN_STAGE_NOT_NEEDED;
    }
    gn_hash x;
    gn_hash_init(&x);
    gn_hash_str(&x, NORMALISE_VERSION);
    int n = 0;
    rc = proc_hash_streams(c, &x, is_input, &n, e);
    if (rc)
        return rc;
    char *ins = instrument_meta(c, e, &rc);
    if (rc)
        return rc;
    gn_hash_str(&x, ins);
    free(ins);
    *h = x.h;
    return 0;
}

int proc_normalise_output(proc_ctx *c, uint64_t *h, gn_err *e)
{
    gn_hash x;
    gn_hash_init(&x);
    int rc = proc_hash_streams(c, &x, is_norm_out, NULL, e);
    *h = x.h;
    return rc;
}

int proc_normalise_run(proc_ctx *c, proc_rows *out, gn_err *e)
{
    gn_norm_report r;
    int rc = gn_normalise(c->s, c->run, &r, e);
    if (rc)
        return rc;
    json_t *m = json_pack(
        "{s:i,s:I,s:I,s:I,s:i,s:i,s:i,s:b,s:b,s:f,s:i,s:{s:f,s:f}}", "streams", r.streams,
        "samples", (json_int_t)r.samples, "flagged", (json_int_t)r.flagged, "skipped_grazing",
        (json_int_t)r.skipped_grazing, "references", r.references, "darks", r.darks, "dark_gains",
        r.dark_gains, "monitor", r.monitor, "shot_known", r.shot_known, "shot", r.shot, "replaced",
        r.replaced, "drift", "min_rel", r.p_min_rel, "max_rel", r.p_max_rel);
    return proc_rows_add(out, "streams", NULL, NULL, 0, m, e);
}

void proc_normalise_figure(const json_t *metrics, char *buf, size_t n)
{
    json_t *m = json_array_get(metrics, 0);
    json_t *d = json_object_get(m, "drift");
    double lo = json_number_value(json_object_get(d, "min_rel"));
    double hi = json_number_value(json_object_get(d, "max_rel"));
    snprintf(buf, n, "%lld samples in %lld streams, %lld references, %lld darks, drift %.2f %%",
             (long long)json_integer_value(json_object_get(m, "samples")),
             (long long)json_integer_value(json_object_get(m, "streams")),
             (long long)json_integer_value(json_object_get(m, "references")),
             (long long)json_integer_value(json_object_get(m, "darks")), 100 * (hi - lo));
}
