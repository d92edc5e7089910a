/* stage_interp.c — the WKB14 interpolation stage of `gonio process`: what `gonio interp
 * --db DB --run RUN -o OUT/interp.bin` does with its defaults (automatic symmetry, no
 * grazing cull, 8-neighbour weights, 10 % held out with seed 1, flagged samples left out),
 * and its figures: lobes, mesh, errors on the held-out samples in both argument orders,
 * wall time. Input hash: the normalised streams it loads, the options and the version. */
#include "stage.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* 2: transmission supports (file version 2), tail-weighted transmission fit, the grazing
 * fill of reflection past the last θo; 3: each DSF's data edge and the cap past it (file
 * version 3); 4: a mirror peak narrower than the detector's shadow takes a neighbour's
 * widths; the transmission support stops at its last sample above the noise and its edge's
 * zeros leave the lobe fit */
#define INTERP_VERSION "interp-wkb14/4"
#define INTERP_HOLDOUT 0.1
#define INTERP_SEED 1
#define INTERP_KNN 8

int proc_interp_hash(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e)
{
    (void)note, (void)nnote;
    gn_hash x;
    gn_hash_init(&x);
    gn_hash_str(&x, INTERP_VERSION);
    gn_hash_f64(&x, INTERP_HOLDOUT);
    gn_hash_u64(&x, INTERP_SEED);
    gn_hash_u64(&x, INTERP_KNN);
    int n = 0;
    int rc = proc_hash_streams(c, &x, proc_is_fittable, &n, e);
    if (!rc && n == 0)
        rc = gn_err_set(e, GN_ENOTFOUND, "%s: run %lld has no normalised primary streams", c->db,
                        (long long)c->run);
    *h = x.h;
    return rc;
}

int proc_load_heldout(proc_ctx *c, gn_fit_data *d, gn_err *e)
{
    gn_fit_data_init(d);
    int rc = gn_fit_data_load_store_flags(d, c->db, c->run, GN_FIT_SKIP_FLAGS, e);
    if (!rc)
        rc = gn_fit_data_weights(d, INTERP_KNN, e);
    if (!rc)
        gn_fit_data_hold_out(d, INTERP_HOLDOUT, INTERP_SEED);
    return rc;
}

static void on_progress(void *ctx, const char *stage, double frac)
{
    proc_ctx *c = ctx;
    if (c->progress)
        c->progress(c->progress_ctx, 2, c->stage, stage, frac, GN_STAGE_RAN, 0);
}

int proc_interp_run(proc_ctx *c, proc_rows *out, gn_err *e)
{
    gn_fit_data d;
    gn_interp *ip = NULL;
    gn_interp_stats st;
    memset(&st, 0, sizeof st);
    char *path = NULL;
    int rc = proc_load_heldout(c, &d, e);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.progress = on_progress;
    o.progress_ctx = c;
    if (!rc)
        rc = gn_interp_build(&d, &o, &ip, &st, e);
    if (!rc)
        rc = proc_out_dir(c, e);
    size_t plen = strlen(c->out_dir) + 16;
    if (!rc && !(path = malloc(plen)))
        rc = gn_err_set(e, GN_ENOMEM, "run %lld: out of memory", (long long)c->run);
    if (!rc) {
        snprintf(path, plen, "%s/interp.bin", c->out_dir);
        rc = gn_interp_save(ip, path, e);
    }
    json_t *m = NULL;
    if (!rc) {
        gn_bsdf_src src;
        gn_interp_src(ip, 0, &src);
        json_t *notes = json_array();
        for (int k = 0; k < st.nnotes; k++)
            json_array_append_new(notes, json_string(st.notes[k]));
        m = json_pack("{s:I,s:s,s:I,s:I,s:{s:I,s:I,s:I},s:f,s:b,s:f,s:o,s:o}", "samples",
                      (json_int_t)d.n, "symmetry", gn_symmetry_name(st.symmetry), "incident",
                      (json_int_t)st.nincident, "lobes", (json_int_t)st.nlobes, "mesh", "vertices",
                      (json_int_t)st.nvertices, "edges", (json_int_t)st.nedges, "triangles",
                      (json_int_t)st.ntriangles, "theta_i_max", st.theta_i_max_deg,
                      "synthesized_normal", st.synthesized_normal, "build_seconds", st.seconds,
                      "held_out", (json_t *)gn_errors_json(&src, gn_interp_parts(ip), &d, NULL, 0),
                      "notes", notes);
        json_t *files = json_array();
        proc_files_add(files, path);
        json_object_set_new(m, "files", files);
    }
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    if (rc) {
        free(path);
        return rc;
    }
    return proc_rows_add(out, "interp", path, NULL, 0, m, e);
}

void proc_interp_figure(const json_t *metrics, char *buf, size_t n)
{
    json_t *m = json_array_get(metrics, 0);
    json_t *h = json_object_get(m, "held_out");
    json_t *r = json_object_get(json_object_get(h, "reflection"), "held_out_samples");
    json_t *t = json_object_get(json_object_get(h, "transmission"), "held_out_samples");
    int k = snprintf(buf, n, "%lld lobes, held-out rel-RMS R %.4g",
                     (long long)json_integer_value(json_object_get(m, "lobes")),
                     json_number_value(json_object_get(r, "rel_rms")));
    if (t && k > 0 && (size_t)k < n)
        snprintf(buf + k, n - (size_t)k, ", T %.4g",
                 json_number_value(json_object_get(t, "rel_rms")));
}
