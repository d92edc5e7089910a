/* json.c — the fit as JSON (issue §3): the paper's parameters under their keys (kd ksr f0r
 * alpha_r kst f0t alpha_t eta_i eta_o [kdt]), the identifiable set with standard errors,
 * what is not identifiable and the rule that fixed it, per-start results, flags and notes,
 * errors on held-out samples, measured vs model R(θi)/T(θi), timings and peak memory; and
 * the reader that turns such a file back into an evaluable model (gonio eval). Doubles are
 * printed with 17 significant digits, so a reload evaluates exactly as the fit did. */
#include "internal.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static json_t *num(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *errors_obj(const gn_fit_errors *e)
{
    return json_pack("{s:I,s:o,s:o}", "n", (json_int_t)e->n, "rel_rms", num(e->rel_rms), "log_rms",
                     num(e->log_rms));
}

static const char *ident_key(int k, int f0r_fixed)
{
    static const char *const keys[GN_FP_N] = {"alpha_r", "alpha_t",   "eta",       "kd",
                                              "ksr_f0r", "ksr_1mf0r", "kst_1mf0t", "kdt"};
    if (k == GN_FP_A && f0r_fixed)
        return "ksr";
    return keys[k];
}

static json_t *build(const gn_fit_result *r, const gn_fit_data *d)
{
    const gn_walter_params *p = &r->params;
    json_t *o = json_object();
    json_object_set_new(o, "fit", json_string("walter"));
    json_object_set_new(o, "model", json_string(gn_model_name(p->model)));
    json_object_set_new(o, "variant", json_string(gn_fit_variant_name(r->variant)));
    json_object_set_new(o, "metric", json_string(gn_fit_metric_name(r->metric)));

    json_t *par = json_object();
    json_object_set_new(par, "kd", num(p->kd));
    json_object_set_new(par, "ksr", num(p->ksr));
    json_object_set_new(par, "f0r", num(p->f0r));
    json_object_set_new(par, "alpha_r", num(p->alpha_r));
    json_object_set_new(par, "kst", num(p->kst));
    json_object_set_new(par, "f0t", num(p->f0t));
    json_object_set_new(par, "alpha_t", num(p->alpha_t));
    json_object_set_new(par, "eta_i", num(p->eta_i));
    json_object_set_new(par, "eta_o", num(p->eta_o));
    if (r->active[GN_FP_KDT])
        json_object_set_new(par, "kdt", num(p->kdt));
    json_object_set_new(o, "parameters", par);

    json_t *id = json_object(), *se = json_object();
    for (int k = 0; k < GN_FP_N; k++) {
        if (!r->active[k])
            continue;
        json_object_set_new(id, ident_key(k, r->f0r_fixed), num(r->p[k]));
        json_object_set_new(se, ident_key(k, r->f0r_fixed), num(r->se[k]));
    }
    json_object_set_new(o, "identifiable", id);
    json_object_set_new(o, "standard_errors", se);
    json_object_set_new(o, "corr_alpha_t_eta", num(r->corr_alphat_eta));

    json_t *ni = json_array();
    json_array_append_new(ni, json_pack("{s:s,s:s}", "parameter", "eta_i", "rule",
                                        "fixed to 1: only eta = eta_o/eta_i enters the model"));
    json_array_append_new(ni, json_pack("{s:s,s:s}", "parameter", "f0t", "rule",
                                        "fixed to ((eta_o-1)/(eta_o+1))^2; only kst*(1-f0t) "
                                        "is determined, kst follows"));
    if (r->variant == GN_FIT_THIN)
        json_array_append_new(ni, json_pack("{s:s,s:s}", "parameter", "eta_o", "rule",
                                            "not used by the thin-sheet lobe; nominal 1.5"));
    if (r->f0r_fixed)
        json_array_append_new(ni, json_pack("{s:s,s:s}", "parameter", "f0r", "rule",
                                            "no grazing reflection data: fixed, ksr fitted"));
    if (!r->active[GN_FP_ALPHA_T])
        json_array_append_new(
            ni, json_pack("{s:s,s:s}", "parameter", "alpha_t", "rule", "no transmission data"));
    json_object_set_new(o, "not_identifiable", ni);

    json_object_set_new(o, "bounds",
                        json_pack("{s:[o,o],s:[o,o],s:[o,o]}", "alpha_r", num(r->lo[0]),
                                  num(r->hi[0]), "alpha_t", num(r->lo[1]), num(r->hi[1]), "eta",
                                  num(r->lo[2]), num(r->hi[2])));

    json_t *st = json_array();
    for (int k = 0; k < r->nstarts; k++) {
        const gn_fit_start *s = &r->starts[k];
        json_array_append_new(st, json_pack("{s:[o,o,o],s:[o,o,o],s:o,s:i,s:b}", "start",
                                            num(s->theta0[0]), num(s->theta0[1]), num(s->theta0[2]),
                                            "result", num(s->theta[0]), num(s->theta[1]),
                                            num(s->theta[2]), "cost", num(s->cost), "iterations",
                                            s->iterations, "converged", s->converged));
    }
    json_object_set_new(o, "starts", st);

    json_t *fl = json_array(), *notes = json_array();
    for (int k = 0; k < 8; k++)
        if (r->flags & (1u << k))
            json_array_append_new(fl, json_string(gn_fit_flag_name(1u << k)));
    for (int k = 0; k < r->nnotes; k++)
        json_array_append_new(notes, json_string(r->notes[k]));
    json_object_set_new(o, "flags", fl);
    json_object_set_new(o, "notes", notes);
    json_object_set_new(o, "diagnostics",
                        json_pack("{s:o,s:o,s:o,s:o,s:o,s:o}", "rcond", num(r->rcond), "anisotropy",
                                  num(r->anisotropy), "residual_corr", num(r->residual_corr),
                                  "halfwidth_r_deg", num(r->halfwidth_r_deg), "halfwidth_t_deg",
                                  num(r->halfwidth_t_deg), "resolution_deg",
                                  num(r->resolution_deg)));

    json_t *er = json_object();
    if (r->held.n)
        json_object_set_new(er, "held_out", errors_obj(&r->held));
    json_object_set_new(er, "train", errors_obj(&r->train));
    json_t *en = json_array();
    for (size_t k = 0; k < r->nenergy; k++) {
        const gn_fit_energy *g = &r->energy[k];
        char hs[2] = {(char)g->hemisphere, 0};
        json_array_append_new(en, json_pack("{s:o,s:o,s:s,s:o,s:o,s:o}", "theta_i", num(g->theta_i),
                                            "phi_i", num(g->phi_i), "hemisphere", hs, "measured",
                                            num(g->measured), "model_at_samples",
                                            num(g->model_at_samples), "model", num(g->model)));
    }
    json_object_set_new(er, "energy", en);
    json_object_set_new(o, "errors", er);

    if (isfinite(r->variant_log_rms[0]))
        json_object_set_new(o, "variants",
                            json_pack("{s:o,s:o,s:o}", "physical", num(r->variant_log_rms[0]),
                                      "cal", num(r->variant_log_rms[1]), "thin",
                                      num(r->variant_log_rms[2])));
    if (d)
        json_object_set_new(
            o, "data",
            json_pack("{s:I,s:I,s:I,s:I,s:I,s:I,s:I,s:I,s:I}", "samples", (json_int_t)d->n, "train",
                      (json_int_t)r->n_train, "fit_stage", (json_int_t)r->n_fit_stage, "groups",
                      (json_int_t)d->ngroups, "dropped_nonfinite", (json_int_t)d->dropped_nonfinite,
                      "dropped_side", (json_int_t)d->dropped_side, "dropped_grazing",
                      (json_int_t)d->dropped_grazing, "negatives", (json_int_t)d->negatives,
                      "dropped_flagged", (json_int_t)d->dropped_flagged));
    json_object_set_new(o, "timing",
                        json_pack("{s:o,s:o,s:o,s:o}", "grid", num(r->seconds_grid), "starts",
                                  num(r->seconds_starts), "refine", num(r->seconds_refine),
                                  "polish", num(r->seconds_polish)));
    json_object_set_new(o, "wall_seconds", num(r->seconds));
    json_object_set_new(o, "peak_memory_kb", json_integer(r->peak_rss_kb));
    return o;
}

char *gn_fit_json_text(const gn_fit_result *r, const gn_fit_data *d)
{
    json_t *o = build(r, d);
    char *s = json_dumps(o, JSON_INDENT(1) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17));
    json_decref(o);
    return s;
}

int gn_fit_json_write(const gn_fit_result *r, const gn_fit_data *d, const char *path, gn_err *e)
{
    char *s = gn_fit_json_text(r, d);
    if (!s)
        return gn_err_set(e, GN_ENOMEM, "fit: cannot format JSON");
    FILE *f = strcmp(path, "-") == 0 ? stdout : fopen(path, "w");
    if (!f) {
        free(s);
        return gn_err_set(e, GN_EIO, "%s: cannot create", path);
    }
    int bad = fputs(s, f) < 0 || fputc('\n', f) == EOF;
    if (f != stdout)
        bad |= fclose(f) != 0;
    else
        bad |= fflush(f) != 0;
    free(s);
    return bad ? gn_err_set(e, GN_EIO, "%s: write failed", path) : 0;
}

static int get_num(json_t *obj, const char *key, double *v, int required, const char *path,
                   gn_err *e)
{
    json_t *x = json_object_get(obj, key);
    if (!x) {
        if (required)
            return gn_err_set(e, GN_EFORMAT, "%s: parameters.%s missing", path, key);
        return 0;
    }
    if (!json_is_number(x))
        return gn_err_set(e, GN_EFORMAT, "%s: parameters.%s is not a number", path, key);
    *v = json_number_value(x);
    return 0;
}

/* e's message (set by a callee that does not know the file; its "bsdf: " dropped) prefixed
 * with "path: what: " (what NULL: "path: "). */
static void prefix_path(gn_err *e, const char *path, const char *what)
{
    if (!e || !e->code)
        return;
    char m[sizeof e->msg];
    snprintf(m, sizeof m, "%s", e->msg);
    int code = e->code;
    gn_err_clear(e);
    const char *tail = strncmp(m, "bsdf: ", 6) == 0 ? m + 6 : m;
    if (what)
        gn_err_set(e, code, "%s: %s: %s", path, what, tail);
    else
        gn_err_set(e, code, "%s: %s", path, tail);
}

int gn_fit_json_load(const char *path, gn_walter *m, gn_walter_params *p, gn_err *e)
{
    json_error_t je;
    json_t *o = json_load_file(path, 0, &je);
    if (!o)
        return gn_err_set(e, GN_EFORMAT, "%s:%d: %s", path, je.line, je.text);
    int rc = 0;
    gn_walter_params q;
    memset(&q, 0, sizeof q);
    const char *model = json_string_value(json_object_get(o, "model"));
    json_t *par = json_object_get(o, "parameters");
    if (!model || !json_is_object(par)) {
        rc = gn_err_set(e, GN_EFORMAT, "%s: not a fit (needs \"model\" and \"parameters\")", path);
        goto out;
    }
    if ((rc = gn_model_from_name(model, &q.model, e))) {
        prefix_path(e, path, NULL);
        goto out;
    }
    static const char *const req[] = {"kd",  "ksr",     "f0r",   "alpha_r", "kst",
                                      "f0t", "alpha_t", "eta_i", "eta_o"};
    double *dst[] = {&q.kd,  &q.ksr,     &q.f0r,   &q.alpha_r, &q.kst,
                     &q.f0t, &q.alpha_t, &q.eta_i, &q.eta_o};
    for (int k = 0; k < 9 && !rc; k++)
        rc = get_num(par, req[k], dst[k], 1, path, e);
    if (!rc)
        rc = get_num(par, "kdt", &q.kdt, 0, path, e);
    if (!rc && q.model == GN_MODEL_ANISO) {
        rc = get_num(par, "alpha_rx", &q.alpha_rx, 1, path, e);
        if (!rc)
            rc = get_num(par, "alpha_ry", &q.alpha_ry, 1, path, e);
    } else {
        q.alpha_rx = q.alpha_ry = q.alpha_r;
    }
    if (!rc && (rc = gn_walter_init(m, &q, e)))
        prefix_path(e, path, "parameters");
    if (!rc && p)
        *p = q;
out:
    json_decref(o);
    return rc;
}
