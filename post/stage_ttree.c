/* stage_ttree.c — the tensor-tree stage of `gonio process`: the interpolant of the interp
 * stage's artifact (read back from its file) tabulated as what `gonio ttree INTERP -o
 * OUT/bsdf.xml --max-bytes 440000` writes — TT3 for isotropic data, TT4 (2^6 at the deepest)
 * otherwise, depth and tolerance chosen for a 0.05 relative-RMS budget against the
 * interpolant within 440 kB a component (R + T no larger than RADIANCE's -g 6 file), the
 * components built side by side, one block per
 * measured component; with a scene spec the scene's error_budget, and only the measured
 * components the scene lists (the others omitted, not zero-filled) — then read back
 * through the XML reader and scored on the same held-out samples as the interp stage, in
 * both argument orders. Input hash: the interp artifact's input hash, the options
 * (budget, components) and the version. */
#include "stage.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* 2: grazing weights, TT4 3^4 sampling, the 2-D cache; 3: TT3 normal incidence, TT4 values
 * to 2 digits, the size bound's bracketing search, the log error in the builder's costs */
#define TTREE_VERSION "ttree/3"
#define TTREE_MAX_BYTES 440000 /* per component: R + T within RADIANCE's -g 6 file size */
#define TTREE_CACHE_STEP 1.0   /* degrees between cached slices (post/srccache.c) */
#define TTREE_CACHE_RES 256    /* and the cells per side of their tables */
/* an anisotropic interpolant (post/srccache2.c): nodes on a 32² Shirley–Chiu grid, 64² tables */
#define TTREE_CACHE2_NODES 32
#define TTREE_CACHE2_RES 64

int proc_ttree_hash(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e)
{
    (void)note, (void)nnote;
    const proc_latest *ip = proc_done(c, "interp");
    json_t *row = ip ? json_array_get(ip->rows, 0) : NULL;
    const char *ih =
        json_string_value(json_object_get(json_object_get(row, "metrics"), "input_hash"));
    if (!ih)
        return gn_err_set(e, GN_ENOTFOUND,
                          "run %lld: tensor trees need the interp stage's artifact",
                          (long long)c->run);
    gn_hash x;
    gn_hash_init(&x);
    gn_hash_str(&x, TTREE_VERSION);
    gn_hash_str(&x, ih);
    gn_hash_f64(&x, c->budget);
    gn_hash_u64(&x, TTREE_MAX_BYTES);
    gn_hash_u64(&x, c->components);
    *h = x.h;
    return 0;
}

static void on_progress(void *ctx, double frac)
{
    proc_ctx *c = ctx;
    if (c->progress)
        c->progress(c->progress_ctx, 2, c->stage, "tree", frac, GN_STAGE_RAN, 0);
}

int proc_ttree_run(proc_ctx *c, proc_rows *out, gn_err *e)
{
    const proc_latest *ipl = proc_done(c, "interp");
    const char *ipath = json_string_value(json_object_get(json_array_get(ipl->rows, 0), "path"));
    if (!ipath)
        return gn_err_set(e, GN_ENOTFOUND, "run %lld: the interp artifact names no file",
                          (long long)c->run);
    gn_repr r;
    int rc = gn_repr_open(ipath, &r, e);
    if (rc)
        return rc;
    gn_bxml x;
    gn_bxml_init(&x, r.isotropic ? GN_BXML_TT3 : GN_BXML_TT4);
    snprintf(x.name, sizeof x.name, "run %lld", (long long)c->run);
    snprintf(x.manufacturer, sizeof x.manufacturer, "gonio");
    snprintf(x.device_type, sizeof x.device_type, "Other");
    gn_bsdf_src src;
    gn_repr_src(&r, 90, &src);
    gn_src_cache *cache = NULL;
    unsigned want = r.parts & c->components; /* measured and asked for */
    if (!want) {
        gn_bxml_free(&x);
        gn_repr_close(&r);
        return gn_err_set(e, GN_ENOTFOUND,
                          "run %lld: the interpolant holds none of the components asked for",
                          (long long)c->run);
    }
    gn_src_cache2 *cache2 = NULL;
    {
        unsigned sides = ((want & ((1u << GN_PART_RF) | (1u << GN_PART_TF))) ? 1u : 0u) |
                         ((want & ((1u << GN_PART_RB) | (1u << GN_PART_TB))) ? 2u : 0u);
        if (r.isotropic) {
            rc = gn_src_cache_new(&src, TTREE_CACHE_STEP, TTREE_CACHE_RES, sides, 0, &cache, e);
            if (!rc)
                gn_src_cache_src(cache, &src);
        } else {
            rc = gn_src_cache2_new(&src, TTREE_CACHE2_NODES, TTREE_CACHE2_RES, sides, 0, 0, &cache2,
                                   e);
            if (!rc)
                gn_src_cache2_src(cache2, &src);
        }
        if (rc) {
            gn_bxml_free(&x);
            gn_repr_close(&r);
            return rc;
        }
    }
    /* the wanted components, built side by side (gn_ttree_build_parts: the same trees as
     * one after another) */
    gn_ttree_opts os[4];
    gn_ttree_stats sts[4];
    gn_ttree *ts[4];
    gn_part ps[4];
    int np = 0;
    for (int p = 0; p < 4; p++) {
        if (!(want & (1u << p)))
            continue;
        gn_ttree_opts *o = &os[np];
        gn_ttree_opts_default(o);
        o->rank = r.isotropic ? 3 : 4;
        o->error_budget = c->budget;
        o->max_bytes = TTREE_MAX_BYTES;
        o->src_reciprocal = 1; /* the interpolant's reflection is reciprocal itself */
        o->digits = r.isotropic ? 0 : 2; /* as gonio ttree's size-capped TT4 */
        if (np == 0) {         /* the first component's progress stands for all */
            o->progress = on_progress;
            o->progress_ctx = c;
        }
        memset(&sts[np], 0, sizeof sts[np]);
        ts[np] = &x.tt[p];
        ps[np++] = (gn_part)p;
    }
    if (!rc && np)
        rc = gn_ttree_build_parts(np, ts, ps, &src, os, sts, 1, e);
    json_t *parts = json_object();
    for (int k = 0; k < np && !rc; k++) {
        const gn_ttree_stats *st = &sts[k];
        x.has[ps[k]] = 1;
        json_object_set_new(parts, gn_part_name(ps[k]),
                            json_pack("{s:i,s:f,s:I,s:f,s:f,s:f}", "max_lg", st->max_lg,
                                      "tolerance", st->tolerance, "leaves", (json_int_t)st->leaves,
                                      "est_rel_rms", st->est_rel_rms, "reciprocity_gap",
                                      st->recip_gap, "seconds", st->seconds));
    }
    char *path = NULL;
    long long bytes = 0;
    if (!rc)
        rc = proc_out_dir(c, e);
    size_t plen = strlen(c->out_dir) + 16;
    if (!rc && !(path = malloc(plen)))
        rc = gn_err_set(e, GN_ENOMEM, "run %lld: out of memory", (long long)c->run);
    if (!rc) {
        snprintf(path, plen, "%s/bsdf.xml", c->out_dir);
        rc = gn_bxml_write(&x, path, &bytes, e);
    }
    gn_bxml_free(&x);
    gn_src_cache_free(cache);
    gn_src_cache2_free(cache2);
    gn_repr_close(&r);
    json_t *m = NULL;
    if (!rc) {
        gn_repr xr;
        gn_fit_data d;
        rc = gn_repr_open(path, &xr, e);
        if (!rc) {
            rc = proc_load_heldout(c, &d, e);
            if (!rc) {
                gn_bsdf_src xs;
                gn_repr_src(&xr, 0, &xs);
                m = json_pack("{s:s,s:I,s:o,s:o}", "kind",
                              xr.isotropic ? "TensorTree3" : "TensorTree4", "bytes",
                              (json_int_t)bytes, "parts", parts, "held_out",
                              (json_t *)gn_errors_json(&xs, xr.parts, &d, NULL, 1));
                parts = NULL;
                json_t *comps = json_array();
                for (int p = 0; p < 4; p++)
                    if (want & (1u << p))
                        json_array_append_new(comps, json_string(gn_part_name((gn_part)p)));
                json_object_set_new(m, "components", comps);
                json_object_set_new(m, "error_budget", json_real(c->budget));
                gn_fit_data_free(&d);
            }
            gn_repr_close(&xr);
        }
    }
    json_decref(parts);
    if (rc) {
        free(path);
        json_decref(m);
        return rc;
    }
    json_t *files = json_array();
    proc_files_add(files, path);
    json_object_set_new(m, "files", files);
    return proc_rows_add(out, "ttree-xml", path, NULL, 0, m, e);
}

void proc_ttree_figure(const json_t *metrics, char *buf, size_t n)
{
    json_t *m = json_array_get(metrics, 0);
    json_t *h = json_object_get(m, "held_out");
    json_t *r = json_object_get(json_object_get(h, "reflection"), "held_out_samples");
    json_t *t = json_object_get(json_object_get(h, "transmission"), "held_out_samples");
    int k = snprintf(buf, n, "%s, %lld bytes, held-out rel-RMS",
                     json_string_value(json_object_get(m, "kind")),
                     (long long)json_integer_value(json_object_get(m, "bytes")));
    if (r && k > 0 && (size_t)k < n)
        k += snprintf(buf + k, n - (size_t)k, " R %.4g (reversed %.4g)",
                      json_number_value(json_object_get(r, "rel_rms")),
                      json_number_value(json_object_get(r, "rel_rms_reversed")));
    if (t && k > 0 && (size_t)k < n)
        snprintf(buf + k, n - (size_t)k, " T %.4g",
                 json_number_value(json_object_get(t, "rel_rms")));
}
