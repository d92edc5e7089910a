/* stage_export.c — the renderer exports stage of `gonio process`: the fit of the fit
 * stage's artifact (read back from its stored JSON, so the exports are a function of that
 * artifact whether the fit ran now or earlier) written for each requested target into
 * OUT/export/ by export/ (export.h: walter.rad + walter.radiance.xml + walter.cal,
 * walter.mitsuba.xml, walter.pbrt, walter.gltf) — one artifact row per target with its
 * files and bytes and what the target cannot represent. The exports hold the scene's
 * components only (all four without a scene), and the RADIANCE tree is built to the
 * scene's error_budget within its max_tree_bytes (defaults 0.05 and 440000 bytes per
 * component); its row's metrics.tree says what it reached, and the stage's figure says
 * when the budget was missed, by how much and at what size. Input hash: the fit
 * artifact's input hash, the targets, the components, budget and cap, and the stage's
 * version. */
#include "stage.h"
#include "export.h"
#include "fit.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define EXPORT_VERSION "export/3" /* 2: per-target names, RADIANCE tree built here; 3: the
                                     scene's components, budget met or missed */
#define TREE_CAP_DEFAULT 440000
#define EXPORT_BASE "walter"

/* The RADIANCE tree's bytes cap per component: the scene's max_tree_bytes or the default. */
static size_t tree_cap(const proc_ctx *c)
{
    return c->tree_max_bytes ? c->tree_max_bytes : TREE_CAP_DEFAULT;
}

int proc_export_hash(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e)
{
    (void)note, (void)nnote;
    const proc_latest *fit = proc_done(c, "fit");
    const char *fh =
        fit ? json_string_value(json_object_get(
                  json_object_get(json_array_get(fit->rows, 0), "metrics"), "input_hash"))
            : NULL;
    if (!fh || !fit->content)
        return gn_err_set(e, GN_ENOTFOUND, "run %lld: exports need the fit stage's artifact",
                          (long long)c->run);
    gn_hash x;
    gn_hash_init(&x);
    gn_hash_str(&x, EXPORT_VERSION);
    gn_hash_str(&x, fh);
    gn_hash_u64(&x, c->exports);
    gn_hash_u64(&x, c->components);
    char b[64];
    snprintf(b, sizeof b, "%.17g %zu", c->budget, tree_cap(c));
    gn_hash_str(&x, b);
    *h = x.h;
    return 0;
}

static double jnum(json_t *o, const char *key)
{
    json_t *v = json_object_get(o, key);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

/* What the exports read of a fit result, back from its JSON (fit/json.c's form). */
static int restore(const char *text, gn_fit_result *r, gn_err *e)
{
    memset(r, 0, sizeof *r);
    json_error_t je;
    json_t *o = json_loads(text, 0, &je);
    json_t *par = json_object_get(o, "parameters");
    json_t *id = json_object_get(o, "identifiable");
    json_t *dg = json_object_get(o, "diagnostics");
    const char *model = json_string_value(json_object_get(o, "model"));
    const char *variant = json_string_value(json_object_get(o, "variant"));
    int rc = 0;
    if (!model || !variant || !json_is_object(par) || !json_is_object(id))
        rc = gn_err_set(e, GN_EFORMAT, "fit artifact: not a fit JSON (%s)",
                        o ? "model, variant, parameters or identifiable missing" : je.text);
    gn_walter_params *p = &r->params;
    if (!rc)
        rc = gn_model_from_name(model, &p->model, e);
    if (!rc)
        rc = gn_fit_variant_from_name(variant, &r->variant, e);
    if (!rc) {
        p->kd = jnum(par, "kd"), p->ksr = jnum(par, "ksr"), p->f0r = jnum(par, "f0r");
        p->alpha_r = p->alpha_rx = p->alpha_ry = jnum(par, "alpha_r");
        p->kst = jnum(par, "kst"), p->f0t = jnum(par, "f0t"), p->alpha_t = jnum(par, "alpha_t");
        p->eta_i = jnum(par, "eta_i"), p->eta_o = jnum(par, "eta_o");
        p->kdt = json_object_get(par, "kdt") ? jnum(par, "kdt") : 0;
        static const char *const keys[GN_FP_N] = {"alpha_r", "alpha_t",   "eta",       "kd",
                                                  "ksr_f0r", "ksr_1mf0r", "kst_1mf0t", "kdt"};
        for (int k = 0; k < GN_FP_N; k++) {
            r->active[k] = json_object_get(id, keys[k]) != NULL;
            r->p[k] = jnum(id, keys[k]);
        }
        if (json_object_get(id, "ksr"))
            r->active[GN_FP_A] = 1, r->f0r_fixed = 1;
        r->halfwidth_r_deg = jnum(dg, "halfwidth_r_deg");
        r->halfwidth_t_deg = jnum(dg, "halfwidth_t_deg");
        r->resolution_deg = jnum(dg, "resolution_deg");
        rc = gn_walter_init(&r->model, p, e);
    }
    json_decref(o);
    return rc;
}

/* Progress of the RADIANCE tree build. */
static void on_progress(void *ctx, double frac)
{
    proc_ctx *c = ctx;
    if (c->progress)
        c->progress(c->progress_ctx, 2, c->stage, "radiance tree", frac, GN_STAGE_RAN, 0);
}

int proc_export_run(proc_ctx *c, proc_rows *out, gn_err *e)
{
    const proc_latest *fit = proc_done(c, "fit");
    gn_fit_result r;
    int rc = restore(fit->content, &r, e);
    if (rc)
        return rc;
    if ((rc = proc_out_dir(c, e)))
        return rc;
    char dir[4096];
    if (snprintf(dir, sizeof dir, "%s/export", c->out_dir) >= (int)sizeof dir)
        return gn_err_set(e, GN_EINVAL, "%s: path too long", c->out_dir);
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return gn_err_set(e, GN_EIO, "%s: cannot create directory: %s", dir, strerror(errno));
    gn_export_opts eo;
    gn_export_opts_default(&eo);
    eo.parts = c->components;
    eo.tree_budget = c->budget;
    eo.tree_max_bytes = tree_cap(c);
    eo.progress = on_progress;
    eo.progress_ctx = c;
    gn_export_repr rep = {GN_EXPORT_FIT, &r, NULL};
    for (int t = 0; t < GN_EXPORT_NTARGETS && !rc; t++) {
        if (!(c->exports & (1u << t)))
            continue;
        char *notes = NULL;
        gn_export_files fl;
        rc = gn_export_repr_write(&rep, (gn_export_target)t, dir, EXPORT_BASE, &eo, &fl, &notes,
                                  e);
        if (!rc && fl.n == 0)
            rc = gn_err_set(e, GN_EINVAL, "export %s: nothing written",
                            gn_export_target_name((gn_export_target)t));
        if (rc) {
            free(notes);
            break;
        }
        json_t *files = json_array();
        long long bytes = 0;
        char path[4096 + 300];
        for (int k = 0; k < fl.n; k++) {
            snprintf(path, sizeof path, "%s/%s", dir, fl.name[k]);
            proc_files_add(files, path);
            long long b = proc_file_size(path);
            if (b < 0) {
                rc = gn_err_set(e, GN_EIO, "%s: the %s export did not write it", path,
                                gn_export_target_name((gn_export_target)t));
                break;
            }
            bytes += b;
        }
        json_t *m = json_pack("{s:s,s:o,s:I,s:s}", "target",
                              gn_export_target_name((gn_export_target)t), "files", files, "bytes",
                              (json_int_t)bytes, "not_representable", notes ? notes : "");
        free(notes);
        if (!rc && fl.tree.built) {
            const gn_export_tree_info *ti = &fl.tree;
            json_t *tj = json_pack("{s:f,s:f,s:b,s:I,s:I,s:I,s:s}", "error", ti->error, "budget",
                                   ti->budget, "met", ti->met, "bytes", (json_int_t)ti->bytes,
                                   "max_component_bytes", (json_int_t)ti->max_component_bytes,
                                   "cap", (json_int_t)ti->cap, "line", ti->line);
            if (m && tj)
                json_object_set_new(m, "tree", tj);
            else
                json_decref(tj);
        }
        if (rc) {
            json_decref(m);
            break;
        }
        char *main_path = strdup(path); /* the last file: the main one */
        rc = proc_rows_add(out, gn_export_target_name((gn_export_target)t), main_path, NULL, 0, m,
                           e);
    }
    return rc;
}

void proc_export_figure(const json_t *metrics, char *buf, size_t n)
{
    long long files = 0, bytes = 0;
    size_t k;
    json_t *m, *tree = NULL;
    json_array_foreach(metrics, k, m)
    {
        files += (long long)json_array_size(json_object_get(m, "files"));
        bytes += (long long)json_integer_value(json_object_get(m, "bytes"));
        if (json_is_object(json_object_get(m, "tree")))
            tree = json_object_get(m, "tree");
    }
    int len = snprintf(buf, n, "%lld file%s, %lld bytes", files, files == 1 ? "" : "s", bytes);
    if (!tree || len < 0 || (size_t)len >= n)
        return;
    double err = json_number_value(json_object_get(tree, "error"));
    double bud = json_number_value(json_object_get(tree, "budget"));
    long long tb = (long long)json_integer_value(json_object_get(tree, "bytes"));
    if (json_is_true(json_object_get(tree, "met")))
        snprintf(buf + len, n - (size_t)len, "; tree error %.3g meets budget %.3g (%lld bytes)",
                 err, bud, tb);
    else
        snprintf(buf + len, n - (size_t)len,
                 "; tree BUDGET MISSED: %.3g over budget %.3g by %.3g at %lld bytes (cap %lld "
                 "per component)",
                 err, bud, err - bud, tb,
                 (long long)json_integer_value(json_object_get(tree, "cap")));
}
