/* normalise.c — gn_normalise: a run's raw primary streams → BSDF streams of the same run,
 * in one transaction. Earlier normalised streams of the run (source 'normalise') are
 * deleted first, so running it again gives the same rows; run.meta gets "normalise". */
#include "internal.h"

#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct stream_rec {
    int64_t id;
    double theta_i, phi_i, upphi;
    int hemisphere;
    char *header;
} stream_rec;

typedef struct stream_list {
    stream_rec *raw;
    size_t nraw, cap;
    int64_t *old;
    size_t nold, ocap;
} stream_list;

static int on_stream(void *ctx, const gn_stream_info *si)
{
    stream_list *l = ctx;
    if (strcmp(si->kind, "primary") != 0)
        return 0;
    if (si->normalised && si->source && strcmp(si->source, "normalise") == 0) {
        if (l->nold == l->ocap) {
            size_t cap = l->ocap ? 2 * l->ocap : 16;
            int64_t *v = realloc(l->old, cap * sizeof *v);
            if (!v)
                return GN_ENOMEM;
            l->old = v, l->ocap = cap;
        }
        l->old[l->nold++] = si->id;
        return 0;
    }
    if (si->normalised || strcmp(si->quantity, "raw") != 0 || !si->hemisphere)
        return 0;
    if (l->nraw == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 16;
        stream_rec *v = realloc(l->raw, cap * sizeof *v);
        if (!v)
            return GN_ENOMEM;
        l->raw = v, l->cap = cap;
    }
    stream_rec *r = &l->raw[l->nraw];
    *r = (stream_rec){si->id, si->theta_i, si->phi_i, si->upphi, si->hemisphere, NULL};
    if (si->header_json && !(r->header = strdup(si->header_json)))
        return GN_ENOMEM;
    l->nraw++;
    return 0;
}

static void list_free(stream_list *l)
{
    for (size_t k = 0; k < l->nraw; k++)
        free(l->raw[k].header);
    free(l->raw);
    free(l->old);
}

/* The normalised stream's header: the raw one without its format and count keys (they
 * describe the raw values), then which stream it was made from. */
static char *derived_header(const stream_rec *r)
{
    json_t *out = json_array();
    json_error_t je;
    json_t *in = r->header ? json_loads(r->header, 0, &je) : NULL;
    size_t i;
    json_t *kv;
    json_array_foreach(in, i, kv)
    {
        const char *key = json_string_value(json_array_get(kv, 0));
        if (key && (strcmp(key, "format:") == 0 || strcmp(key, "format") == 0 ||
                    strcmp(key, "datapoints_in_file") == 0))
            continue;
        json_array_append(out, kv);
    }
    json_decref(in);
    char id[32];
    snprintf(id, sizeof id, "%lld", (long long)r->id);
    json_array_append_new(out, json_pack("[ss]", "normalised_from_stream", id));
    char *txt = json_dumps(out, JSON_COMPACT);
    json_decref(out);
    return txt;
}

/* run.meta with "normalise" set to the report's figures. */
static int write_meta(gn_store *s, const gn_norm_report *rep, gn_err *e)
{
    char *meta = NULL;
    int rc = gn_store_run_meta(s, rep->run, &meta, e);
    if (rc)
        return rc;
    json_error_t je;
    json_t *root = meta ? json_loads(meta, 0, &je) : NULL;
    if (meta && !json_is_object(root)) {
        json_decref(root);
        free(meta);
        return gn_err_set(e, GN_EFORMAT, "run %lld: run.meta is not a JSON object",
                          (long long)rep->run);
    }
    free(meta);
    if (!root)
        root = json_object();
    json_t *n = json_pack("{s:i,s:i,s:i,s:I,s:i,s:I,s:I,s:b,s:f,s:b,s:f,s:f,s:s}", "references",
                          rep->references, "darks", rep->darks, "dark_gains", rep->dark_gains,
                          "samples", (json_int_t)rep->samples, "streams", rep->streams, "flagged",
                          (json_int_t)rep->flagged, "skipped_grazing",
                          (json_int_t)rep->skipped_grazing, "monitor", rep->monitor, "shot",
                          rep->shot, "shot_known", rep->shot_known, "p_min_rel", rep->p_min_rel,
                          "p_max_rel", rep->p_max_rel, "reference", "beam_scan");
    char *txt = NULL;
    if (n && json_object_set_new(root, "normalise", n) == 0)
        txt = json_dumps(root, JSON_COMPACT);
    json_decref(root);
    if (!txt)
        return gn_err_set(e, GN_ENOMEM, "run %lld: cannot encode the run's meta",
                          (long long)rep->run);
    rc = gn_store_run_meta_set(s, rep->run, txt, e);
    free(txt);
    return rc;
}

typedef struct pstat {
    double min, max, sum;
    int64_t n;
} pstat;

/* One raw stream: read, normalise, write. Missing darks are counted per gain, not fatal
 * here (the caller refuses the whole run with the count). */
static int do_stream(gn_store *s, gn_writer *w, const gn_norm_cal *c, const stream_rec *r,
                     norm_samples *buf, double **pbuf, size_t *pcap, pstat *ps,
                     int64_t missing[NORM_MAX_GAIN + 1], gn_norm_report *rep, gn_err *e)
{
    buf->n = 0;
    int rc = gn_store_samples(s, r->id, norm_samples_collect, buf, e);
    if (rc == GN_ENOMEM)
        return gn_err_set(e, rc, "run %lld: out of memory reading stream %lld", (long long)rep->run,
                          (long long)r->id);
    if (rc)
        return rc;
    if (buf->n > *pcap) {
        double *p = realloc(*pbuf, buf->n * sizeof *p);
        if (!p)
            return gn_err_set(e, GN_ENOMEM, "run %lld: out of memory", (long long)rep->run);
        *pbuf = p, *pcap = buf->n;
    }
    for (size_t k = 0; k < buf->n; k++) {
        int g = buf->x[k].gain;
        if (g < 0 || g >= NORM_MAX_GAIN || c->dark[g].n == 0)
            missing[g >= 0 && g < NORM_MAX_GAIN ? g : NORM_MAX_GAIN]++;
    }
    int64_t miss = 0;
    int mg = -1;
    if ((rc = gn_norm_cal_apply(c, buf->x, buf->n, *pbuf, &miss, &mg, e)))
        return rc;
    if (miss)
        return 0;
    char *hdr = derived_header(r);
    if (!hdr)
        return gn_err_set(e, GN_ENOMEM, "run %lld: out of memory", (long long)rep->run);
    gn_stream_new sn = {.run = rep->run,
                        .kind = "primary",
                        .theta_i = r->theta_i,
                        .phi_i = r->phi_i,
                        .hemisphere = r->hemisphere,
                        .quantity = "BSDF",
                        .unit = "1/sr",
                        .channels = 1,
                        .upphi = r->upphi,
                        .normalised = 1,
                        .source = "normalise",
                        .header_json = hdr};
    int64_t id = 0;
    rc = gn_store_stream_create(s, &sn, &id, e);
    free(hdr);
    if (rc)
        return rc;
    rep->streams++;
    for (size_t k = 0; k < buf->n && !rc; k++) {
        gn_sample *x = &buf->x[k];
        if (isnan(x->v[0])) {
            rep->skipped_grazing++;
            continue;
        }
        double P = (*pbuf)[k];
        ps->min = fmin(ps->min, P), ps->max = fmax(ps->max, P), ps->sum += P, ps->n++;
        x->stream = id;
        x->v[1] = x->v[2] = NAN;
        rep->samples++;
        rep->flagged += (x->flags & GN_NORM_FLAGGED) != 0;
        rc = gn_writer_put(w, x, NULL, e);
    }
    return rc;
}

static int missing_error(int64_t run, const int64_t missing[NORM_MAX_GAIN + 1], gn_err *e)
{
    for (int g = 0; g <= NORM_MAX_GAIN; g++) {
        if (!missing[g])
            continue;
        if (g == NORM_MAX_GAIN)
            return gn_err_set(e, GN_ENOTFOUND,
                              "run %lld: %lld samples have no gain range or one outside 0–%d",
                              (long long)run, (long long)missing[g], NORM_MAX_GAIN - 1);
        return gn_err_set(e, GN_ENOTFOUND,
                          "run %lld: no dark at gain range %d (%lld samples need it) — the "
                          "plan's darks must read every gain range it measures with",
                          (long long)run, g, (long long)missing[g]);
    }
    return 0;
}

int gn_normalise(gn_store *s, int64_t run, gn_norm_report *rep, gn_err *e)
{
    double t0 = gn_store_monotonic();
    memset(rep, 0, sizeof *rep);
    rep->run = run;
    gn_run_info ri;
    stream_list l = {0};
    gn_norm_cal *c = NULL;
    gn_writer *w = NULL;
    norm_samples buf = {0};
    double *pbuf = NULL;
    size_t pcap = 0;
    int64_t missing[NORM_MAX_GAIN + 1] = {0};
    pstat ps = {INFINITY, -INFINITY, 0, 0};
    int rc = gn_store_run_get(s, run, &ri, e);
    if (!rc)
        rc = gn_store_index(s, e);
    if (!rc && (rc = gn_store_streams(s, run, on_stream, &l, e)) == GN_ENOMEM)
        gn_err_set(e, rc, "run %lld: out of memory", (long long)run);
    if (!rc && l.nraw == 0)
        rc = gn_err_set(e, GN_ENOTFOUND, "run %lld: no raw primary streams to normalise",
                        (long long)run);
    if (!rc)
        rc = gn_norm_cal_load(s, run, &c, e);
    if (!rc)
        gn_norm_cal_describe(c, rep);
    if (!rc)
        rc = gn_store_begin(s, e);
    for (size_t k = 0; k < l.nold && !rc; k++)
        rc = gn_store_stream_delete(s, l.old[k], e);
    rep->replaced = (int)l.nold;
    if (!rc)
        rc = gn_writer_open(&w, s, 0, e);
    for (size_t k = 0; k < l.nraw && !rc; k++)
        rc = do_stream(s, w, c, &l.raw[k], &buf, &pbuf, &pcap, &ps, missing, rep, e);
    if (!rc)
        rc = missing_error(run, missing, e);
    if (!rc && ps.n > 0) {
        double mean = ps.sum / (double)ps.n;
        rep->p_min_rel = ps.min / mean;
        rep->p_max_rel = ps.max / mean;
    }
    if (!rc)
        rc = write_meta(s, rep, e);
    if (!rc)
        rc = gn_store_commit(s, e);
    if (rc)
        gn_store_rollback(s);
    gn_writer_close(w, NULL);
    gn_norm_cal_free(c);
    list_free(&l);
    free(buf.x);
    free(pbuf);
    rep->seconds = gn_store_monotonic() - t0;
    return rc;
}

int gn_normalise_path(const char *db, int64_t run, gn_norm_report *rep, gn_err *e)
{
    gn_store *s = NULL;
    int rc = gn_store_open(&s, db, GN_STORE_RW, e);
    if (!rc)
        rc = gn_normalise(s, run, rep, e);
    gn_store_close(s);
    return rc;
}
