/* cmd_export.c — `gonio export mountain RUN --db DB --dir D`: one pab-opto file per
 * incident direction and hemisphere, with the stored header (unknown keys included) and
 * the keys RADIANCE's pabopto2bsdf needs, values printed so a re-import is exact. */
#include "cli.h"
#include "pabopto.h"
#include "store.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char usage_text[] =
    "usage: gonio export mountain RUN --db DB --dir D [--raw] [--json]\n"
    "  Write the primary streams of RUN as pab-opto Mountain files D/r_TT_PPP.txt and\n"
    "  D/t_TT_PPP.txt (reflection, transmission; TT = theta_i, PPP = phi_i in degrees).\n"
    "  Streams with the same incident direction and hemisphere go into one file.\n"
    "  --raw    also write raw detector streams (#format: ... [uA]); RADIANCE rejects them\n"
    "  --json   print {\"run\", \"files\": [{\"file\", \"samples\"}]}\n";

typedef struct stream_rec {
    int64_t id;
    double theta_i, phi_i, upphi;
    int hemisphere, channels, raw;
    char *quantity, *unit, *header;
    int64_t samples;
    int group; /* index of the first stream with the same file */
} stream_rec;

typedef struct collect {
    stream_rec *v;
    size_t n, cap;
    int raw;
} collect;

static char *dup_or_null(const char *s)
{
    return s ? strdup(s) : NULL;
}

static int collect_stream(void *ctx, const gn_stream_info *si)
{
    collect *c = ctx;
    if (strcmp(si->kind, "primary") != 0 || !si->hemisphere)
        return 0;
    int raw = strcmp(si->quantity, "raw") == 0;
    if (raw && !c->raw)
        return 0;
    if (c->n == c->cap) {
        size_t cap = c->cap ? 2 * c->cap : 16;
        stream_rec *v = realloc(c->v, cap * sizeof *v);
        if (!v)
            return GN_ENOMEM;
        c->v = v, c->cap = cap;
    }
    stream_rec *r = &c->v[c->n++];
    *r = (stream_rec){si->id, si->theta_i, si->phi_i, si->upphi, si->hemisphere, si->channels,
                      raw, dup_or_null(si->quantity), dup_or_null(si->unit),
                      dup_or_null(si->header_json), si->samples, (int)c->n - 1};
    for (size_t k = 0; k + 1 < c->n; k++)
        if (c->v[k].theta_i == r->theta_i && c->v[k].phi_i == r->phi_i &&
            c->v[k].hemisphere == r->hemisphere) {
            r->group = (int)k;
            break;
        }
    return 0;
}


/* The header keys of a file: the stored ones with datapoints_in_file updated, plus any key
 * pabopto2bsdf needs that the source lacked (before #format:, which stays last). */
typedef struct keylist {
    gn_pab_key k[256];
    char *owned[256];
    size_t n, nowned;
} keylist;

static void kl_add(keylist *kl, const char *key, const char *value, int copy)
{
    if (kl->n >= sizeof kl->k / sizeof kl->k[0])
        return;
    char *v = copy ? strdup(value) : (char *)value;
    if (copy)
        kl->owned[kl->nowned++] = v;
    kl->k[kl->n++] = (gn_pab_key){(char *)key, v};
}

static int has_key(const keylist *kl, const char *key)
{
    for (size_t j = 0; j < kl->n; j++)
        if (strcmp(kl->k[j].key, key) == 0)
            return 1;
    return 0;
}

static int build_keys(keylist *kl, json_t **hdr, const stream_rec *r, const char *sample_name,
                      int64_t count, gn_err *e)
{
    memset(kl, 0, sizeof *kl);
    *hdr = NULL;
    char num[64];
    gn_pab_key format = {NULL, NULL};
    if (r->header) {
        json_error_t je;
        *hdr = json_loads(r->header, 0, &je);
        if (!json_is_array(*hdr))
            return gn_err_set(e, GN_EFORMAT, "stream %lld: stored header is not a JSON array",
                              (long long)r->id);
        size_t i;
        json_t *kv;
        json_array_foreach(*hdr, i, kv)
        {
            const char *key = json_string_value(json_array_get(kv, 0));
            const char *val = json_string_value(json_array_get(kv, 1));
            if (!key || !val)
                return gn_err_set(e, GN_EFORMAT, "stream %lld: stored header entry %zu is not "
                                  "[key, value]", (long long)r->id, i);
            if (strcmp(key, "format:") == 0 || strcmp(key, "format") == 0) {
                format = (gn_pab_key){(char *)key, (char *)val};
            } else if (strcmp(key, "datapoints_in_file") == 0) {
                snprintf(num, sizeof num, "%lld", (long long)count);
                kl_add(kl, key, num, 1);
            } else {
                kl_add(kl, key, val, 0);
            }
        }
    }
    if (!has_key(kl, "sample_name")) {
        char q[160];
        snprintf(q, sizeof q, "\"%s\"", sample_name && *sample_name ? sample_name : "unnamed");
        kl_add(kl, "sample_name", q, 1);
    }
    if (!has_key(kl, "incident_angle") && !(has_key(kl, "intheta") && has_key(kl, "inphi"))) {
        kl_add(kl, "intheta", gn_fmt_double(num, sizeof num, r->theta_i), 1);
        kl_add(kl, "inphi", gn_fmt_double(num, sizeof num, r->phi_i), 1);
    }
    if (r->upphi != 0 && !has_key(kl, "upphi"))
        kl_add(kl, "upphi", gn_fmt_double(num, sizeof num, r->upphi), 1);
    if (r->channels == 3 && !has_key(kl, "colorimetry:"))
        kl_add(kl, "colorimetry:", "CIE-XYZ", 0);
    if (!has_key(kl, "datapoints_in_file")) {
        snprintf(num, sizeof num, "%lld", (long long)count);
        kl_add(kl, "datapoints_in_file", num, 1);
    }
    if (format.key) {
        kl_add(kl, format.key, format.value, 0);
    } else {
        char f[96];
        snprintf(f, sizeof f, "theta\tphi\t%s", r->raw ? (r->unit ? r->unit : "[raw]")
                                                       : r->quantity);
        kl_add(kl, "format:", f, 1);
    }
    return 0;
}

static void kl_free(keylist *kl, json_t *hdr)
{
    for (size_t j = 0; j < kl->nowned; j++)
        free(kl->owned[j]);
    json_decref(hdr);
}

typedef struct put_ctx {
    gn_pab_writer *w;
    gn_err *e;
} put_ctx;

static int put_sample(void *ctx, const gn_sample *x)
{
    put_ctx *p = ctx;
    gn_pab_sample ps = {x->theta, x->phi, {x->v[0], x->v[1], x->v[2]}, 0};
    return gn_pab_writer_put(p->w, &ps, p->e);
}

int cmd_export(int argc, char **argv)
{
    const char *db = NULL, *dir = NULL;
    int json = 0, raw = 0;
    cli_opt opts[] = {CLI_VAL("db", &db), CLI_VAL("dir", &dir), CLI_FLAG("json", &json),
                      CLI_FLAG("raw", &raw)};
    const char *pos[64];
    int npos = 0;
    int rc = cli_parse(argc, argv, 2, opts, 4, pos, 64, &npos, usage_text);
    if (rc)
        return rc;
    long long run = 0;
    if (npos < 1 || strcmp(pos[0], "mountain") != 0)
        return cli_usage("export", usage_text, "missing or unknown format (mountain)");
    if (npos != 2 || cli_run_id(pos[1], &run))
        return cli_usage("export", usage_text, "expected one run id (a positive integer)");
    if (!db || !dir)
        return cli_usage("export", usage_text, "--db and --dir are required");

    gn_err e;
    gn_err_clear(&e);
    gn_store *s = NULL;
    collect c = {.raw = raw};
    gn_run_info ri;
    json_t *files = json_array();
    if ((rc = gn_store_open(&s, db, GN_STORE_RDONLY, &e)) ||
        (rc = gn_store_run_get(s, run, &ri, &e)) ||
        (rc = gn_store_streams(s, run, collect_stream, &c, &e)))
        goto out;
    if (c.n == 0) {
        rc = gn_err_set(&e, GN_ENOTFOUND, "run %lld has no %sprimary streams to export%s", run,
                        raw ? "" : "normalised ", raw ? "" : " (raw streams need --raw)");
        goto out;
    }
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        rc = gn_err_set(&e, GN_EIO, "%s: cannot create directory: %s", dir, strerror(errno));
        goto out;
    }
    for (size_t k = 0; k < c.n && !rc; k++) {
        stream_rec *r = &c.v[k];
        if (r->group != (int)k)
            continue; /* written with its group's first stream */
        int64_t count = 0;
        for (size_t j = k; j < c.n; j++)
            if (c.v[j].group == (int)k)
                count += c.v[j].samples;
        char tn[40], pn[40], path[4096];
        cli_angle_name(tn, sizeof tn, r->theta_i, 2);
        cli_angle_name(pn, sizeof pn, r->phi_i, 3);
        snprintf(path, sizeof path, "%s/%c_%s_%s.txt", dir, r->hemisphere, tn, pn);
        keylist kl;
        json_t *hdr;
        gn_pab_writer *w = NULL;
        if (!(rc = build_keys(&kl, &hdr, r, ri.sample_name, count, &e)))
            rc = gn_pab_writer_open(&w, path, kl.k, kl.n, r->channels, &e);
        kl_free(&kl, hdr);
        put_ctx pc = {w, &e};
        for (size_t j = k; j < c.n && !rc; j++)
            if (c.v[j].group == (int)k)
                rc = gn_store_samples(s, c.v[j].id, put_sample, &pc, &e);
        int crc = gn_pab_writer_close(w, &e);
        if (!rc)
            rc = crc;
        if (!rc)
            json_array_append_new(files, json_pack("{s:s,s:I}", "file", path, "samples",
                                                   (json_int_t)count));
    }
out:
    for (size_t k = 0; k < c.n; k++)
        free(c.v[k].quantity), free(c.v[k].unit), free(c.v[k].header);
    free(c.v);
    gn_store_close(s);
    if (rc) {
        json_decref(files);
        return cli_fail("export", &e);
    }
    if (json) {
        json_t *o = json_pack("{s:I,s:o}", "run", (json_int_t)run, "files", files);
        char *txt = json_dumps(o, JSON_COMPACT);
        puts(txt);
        free(txt);
        json_decref(o);
    } else {
        size_t i;
        json_t *f;
        json_array_foreach(files, i, f) printf("%s\t%lld\n",
                                               json_string_value(json_object_get(f, "file")),
                                               (long long)json_integer_value(
                                                   json_object_get(f, "samples")));
        json_decref(files);
    }
    return 0;
}
