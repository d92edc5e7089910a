/* stage_fit.c — the Walter fit stage of `gonio process`: what `gonio fit walter --db DB
 * --run RUN` does with its default options (hold-out 0.1 with seed 1, no grazing cut,
 * 8-neighbour solid-angle weights, gn_fit_opts_default), the fit JSON written to
 * OUT/fit.json and stored as the artifact's content. Its input hash covers the normalised
 * streams the fit loads (ids, directions, sample counts, highest sample ids), every option
 * that changes the result and the stage's version. */
#include "stage.h"
#include "fit.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Bump when the fit's results change for the same input and options. */
#define FIT_VERSION "fit-walter/1"
#define FIT_HOLDOUT 0.1
#define FIT_HOLDOUT_SEED 1
#define FIT_KNN 8
#define FIT_GRAZING 90.0


static void hash_opts(gn_hash *h, const gn_fit_opts *o)
{
    gn_hash_str(h, FIT_VERSION);
    gn_hash_u64(h, (uint64_t)o->variant);
    gn_hash_u64(h, (uint64_t)o->metric);
    gn_hash_u64(h, (uint64_t)o->nstarts);
    gn_hash_u64(h, (uint64_t)o->polish);
    gn_hash_f64(h, o->robust_scale);
    gn_hash_u64(h, (uint64_t)(int64_t)o->kdt);
    gn_hash_f64(h, o->f0r_fixed);
    gn_hash_f64(h, o->alpha_min);
    gn_hash_f64(h, o->alpha_max);
    gn_hash_f64(h, o->eta_min);
    gn_hash_f64(h, o->eta_max);
    gn_hash_f64(h, o->resolution_deg);
    gn_hash_u64(h, (uint64_t)o->subsample);
    gn_hash_u64(h, (uint64_t)o->max_iter);
    gn_hash_u64(h, (uint64_t)o->include_flagged);
    gn_hash_f64(h, FIT_HOLDOUT);
    gn_hash_u64(h, FIT_HOLDOUT_SEED);
    gn_hash_u64(h, FIT_KNN);
    gn_hash_f64(h, FIT_GRAZING);
}

int proc_fit_hash(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e)
{
    (void)note, (void)nnote;
    gn_hash x;
    gn_hash_init(&x);
    gn_fit_opts o;
    gn_fit_opts_default(&o);
    hash_opts(&x, &o);
    int n = 0;
    int rc = proc_hash_streams(c, &x, proc_is_fittable, &n, e);
    if (!rc && n == 0)
        rc = gn_err_set(e, GN_ENOTFOUND, "%s: run %lld has no normalised primary streams", c->db,
                        (long long)c->run);
    *h = x.h;
    return rc;
}

static void on_progress(void *ctx, const char *stage, double frac)
{
    proc_ctx *c = ctx;
    if (c->progress)
        c->progress(c->progress_ctx, 2, c->stage, stage, frac, GN_STAGE_RAN, 0);
}

static json_t *num(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *metrics_of(const gn_fit_result *r, const gn_fit_data *d)
{
    const gn_walter_params *p = &r->params;
    json_t *par = json_pack("{s:o,s:o,s:o,s:o,s:o,s:o,s:o,s:o,s:o,s:o}", "kd", num(p->kd), "ksr",
                            num(p->ksr), "f0r", num(p->f0r), "alpha_r", num(p->alpha_r), "kst",
                            num(p->kst), "f0t", num(p->f0t), "alpha_t", num(p->alpha_t), "eta_i",
                            num(p->eta_i), "eta_o", num(p->eta_o), "kdt", num(p->kdt));
    json_t *flags = json_array();
    for (int k = 0; k < 8; k++)
        if (r->flags & (1u << k))
            json_array_append_new(flags, json_string(gn_fit_flag_name(1u << k)));
    return json_pack("{s:s,s:s,s:I,s:I,s:I,s:I,s:{s:I,s:o,s:o},s:{s:I,s:o,s:o},s:o,s:o,s:o,s:f}",
                     "model", gn_model_name(p->model), "variant", gn_fit_variant_name(r->variant),
                     "samples", (json_int_t)d->n, "train", (json_int_t)r->n_train,
                     "dropped_flagged", (json_int_t)d->dropped_flagged, "groups",
                     (json_int_t)d->ngroups, "held_out", "n", (json_int_t)r->held.n, "rel_rms",
                     num(r->held.rel_rms), "log_rms", num(r->held.log_rms), "train_errors", "n",
                     (json_int_t)r->train.n, "rel_rms", num(r->train.rel_rms), "log_rms",
                     num(r->train.log_rms), "parameters", par, "eta", num(p->eta_o / p->eta_i),
                     "flags", flags, "fit_seconds", r->seconds);
}

int proc_fit_run(proc_ctx *c, proc_rows *out, gn_err *e)
{
    gn_fit_opts o;
    gn_fit_opts_default(&o);
    o.progress = on_progress;
    o.progress_ctx = c;
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_result r;
    memset(&r, 0, sizeof r);
    char *text = NULL, *path = NULL;
    int rc = gn_fit_data_load_store_flags(&d, c->db, c->run, GN_FIT_SKIP_FLAGS, e);
    if (!rc)
        gn_fit_data_cut_grazing(&d, FIT_GRAZING);
    if (!rc)
        rc = gn_fit_data_weights(&d, FIT_KNN, e);
    if (!rc)
        gn_fit_data_hold_out(&d, FIT_HOLDOUT, FIT_HOLDOUT_SEED);
    if (!rc)
        rc = gn_fit_walter(&d, &o, &r, e);
    if (!rc && !(text = gn_fit_json_text(&r, &d)))
        rc = gn_err_set(e, GN_ENOMEM, "run %lld: cannot format the fit as JSON", (long long)c->run);
    if (!rc)
        rc = proc_out_dir(c, e);
    size_t plen = strlen(c->out_dir) + 16;
    if (!rc && !(path = malloc(plen)))
        rc = gn_err_set(e, GN_ENOMEM, "run %lld: out of memory", (long long)c->run);
    if (!rc) {
        snprintf(path, plen, "%s/fit.json", c->out_dir);
        FILE *f = fopen(path, "w");
        if (!f)
            rc = gn_err_set(e, GN_EIO, "%s: cannot create", path);
        else if ((fputs(text, f) < 0) | (fputc('\n', f) == EOF) | (fclose(f) != 0))
            rc = gn_err_set(e, GN_EIO, "%s: write failed", path);
    }
    json_t *m = NULL;
    if (!rc) {
        m = metrics_of(&r, &d);
        json_t *files = json_array();
        proc_files_add(files, path);
        json_object_set_new(m, "files", files);
    }
    gn_fit_result_free(&r);
    gn_fit_data_free(&d);
    if (rc) {
        free(text);
        free(path);
        return rc;
    }
    return proc_rows_add(out, "fit-json", path, text, strlen(text), m, e);
}

void proc_fit_figure(const json_t *metrics, char *buf, size_t n)
{
    json_t *m = json_array_get(metrics, 0);
    json_t *h = json_object_get(m, "held_out");
    snprintf(buf, n, "held-out rel-RMS %.4g, log-RMS %.4g (%lld samples)",
             json_number_value(json_object_get(h, "rel_rms")),
             json_number_value(json_object_get(h, "log_rms")),
             (long long)json_integer_value(json_object_get(m, "samples")));
}
