/* test_norm_idem.c — normalising twice gives the same rows: the same number of normalised
 * streams and samples (the first ones replaced, not doubled) with bit-identical values,
 * σ and flags; the raw streams are untouched (compared sample by sample); run.meta keeps
 * what it had and gets "normalise" with the counts; flags are copied (2 % of the reads
 * flagged saturated) and the fit's store loader leaves those out unless asked; the
 * normalised stream's header names its raw stream and no longer says [uA]; a run whose
 * meta lacks "instrument" normalises with shot noise 0 and says so. */
#include "check.h"
#include "fit.h"
#include "normtest.h"

#include <jansson.h>
#include <sqlite3.h>
#include <stdio.h>

static int same_sample(const gn_sample *a, const gn_sample *b)
{
    return memcmp(&a->v[0], &b->v[0], sizeof(double)) == 0 &&
           memcmp(&a->sigma, &b->sigma, sizeof(double)) == 0 && a->theta == b->theta &&
           a->phi == b->phi && a->t == b->t && a->gain == b->gain && a->flags == b->flags;
}

typedef struct hdr_ctx {
    int64_t raw[2]; /* raw primary stream ids by hemisphere (r, t); they come first */
    int ok, seen;
} hdr_ctx;

static int on_stream(void *ctx, const gn_stream_info *si)
{
    hdr_ctx *c = ctx;
    if (strcmp(si->kind, "primary") != 0)
        return 0;
    int h = si->hemisphere == 't';
    if (!si->normalised) {
        c->raw[h] = si->id;
        return 0;
    }
    char want[64];
    snprintf(want, sizeof want, "[\"normalised_from_stream\",\"%lld\"]", (long long)c->raw[h]);
    c->seen++;
    c->ok &= si->header_json && strstr(si->header_json, want) && !strstr(si->header_json, "[uA]") &&
             strstr(si->header_json, "sample_name") && strcmp(si->quantity, "BSDF") == 0 &&
             strcmp(si->unit, "1/sr") == 0 && strcmp(si->source, "normalise") == 0;
    return 0;
}

int main(void)
{
    const char *db = GN_BINARY_DIR "/test_norm_idem.db";
    gn_walter_params p = cap_walter_params;
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    static const double ti[] = {20};
    cap_spec sp;
    cap_defaults(&sp);
    sp.model = &m;
    sp.n_inc = 1;
    sp.theta_i = ti;
    sp.dtheta = 3;
    sp.dphi = 6;
    sp.ref_every = 2;
    sp.dark_every = 3;
    sp.flag_frac = 0.02;
    cap_out co;
    CHECK(cap_build(db, &sp, &co) == 0);
    CHECK(co.flagged > 0);
    nt_set raw0, raw1, a, b;
    CHECK(nt_load(db, co.run, 0, &raw0) == 0 && raw0.n == co.primary);

    gn_norm_report r1, r2;
    CHECK_MSG(gn_normalise_path(db, co.run, &r1, &e) == 0, "%s", e.msg);
    CHECK(r1.replaced == 0 && r1.streams == 2 && r1.samples == (int64_t)co.primary);
    CHECK(r1.flagged == (int64_t)co.flagged);
    CHECK(nt_load(db, co.run, 1, &a) == 0);
    CHECK_MSG(gn_normalise_path(db, co.run, &r2, &e) == 0, "%s", e.msg);
    CHECK(r2.replaced == 2 && r2.streams == 2 && r2.samples == r1.samples);
    CHECK(nt_load(db, co.run, 1, &b) == 0);
    CHECK(a.n == co.primary && b.n == a.n && a.streams == 2 && b.streams == 2);
    size_t same = 0, flagged = 0;
    for (size_t k = 0; k < a.n && k < b.n; k++) {
        same += same_sample(&a.v[k].x, &b.v[k].x);
        flagged += (a.v[k].x.flags & GN_SAMPLE_SATURATED) != 0;
    }
    CHECK(same == a.n);
    CHECK(flagged == co.flagged);
    CHECK(nt_load(db, co.run, 0, &raw1) == 0 && raw1.n == raw0.n);
    same = 0;
    for (size_t k = 0; k < raw0.n && k < raw1.n; k++)
        same += same_sample(&raw0.v[k].x, &raw1.v[k].x) &&
                raw0.v[k].x.stream == raw1.v[k].x.stream && isnan(raw1.v[k].x.sigma);
    CHECK(same == raw0.n); /* raw untouched (sigma stays NULL) */

    /* streams and meta */
    gn_store *s = NULL;
    CHECK(gn_store_open(&s, db, GN_STORE_RDONLY, &e) == 0);
    hdr_ctx hc = {{0, 0}, 1, 0};
    CHECK(gn_store_streams(s, co.run, on_stream, &hc, &e) == 0 && hc.ok && hc.seen == 2);
    gn_run_info ri;
    CHECK(gn_store_run_get(s, co.run, &ri, &e) == 0 && ri.streams == 3 + 2 + 2);
    char *meta = NULL;
    CHECK(gn_store_run_meta(s, co.run, &meta, &e) == 0 && meta);
    json_error_t je;
    json_t *root = meta ? json_loads(meta, 0, &je) : NULL;
    json_t *nm = json_object_get(root, "normalise");
    CHECK(json_integer_value(json_object_get(nm, "samples")) == (json_int_t)co.primary);
    CHECK(json_integer_value(json_object_get(nm, "references")) == r2.references);
    CHECK(json_integer_value(json_object_get(nm, "darks")) == r2.darks);
    CHECK(json_integer_value(json_object_get(nm, "flagged")) == (json_int_t)co.flagged);
    CHECK(json_number_value(json_object_get(json_object_get(root, "instrument"), "shot")) ==
          sp.shot);
    CHECK(json_string_value(json_object_get(root, "plan_name")) != NULL);
    json_decref(root);
    free(meta);
    gn_store_close(s);

    /* the fit leaves flagged samples out by default */
    gn_fit_data d;
    gn_fit_data_init(&d);
    CHECK_MSG(gn_fit_data_load_store(&d, db, co.run, &e) == 0, "%s", e.msg);
    CHECK(d.n + d.dropped_side + d.dropped_nonfinite == co.primary - co.flagged);
    CHECK(d.dropped_flagged == co.flagged);
    gn_fit_data_free(&d);
    gn_fit_data_init(&d);
    CHECK(gn_fit_data_load_store_flags(&d, db, co.run, 0, &e) == 0);
    CHECK(d.n + d.dropped_side + d.dropped_nonfinite == co.primary && d.dropped_flagged == 0);
    gn_fit_data_free(&d);

    /* without "instrument" in run.meta: shot 0, said so */
    sp.meta_shot = 0;
    sp.flag_frac = 0;
    CHECK(cap_build(db, &sp, &co) == 0);
    CHECK_MSG(gn_normalise_path(db, co.run, &r1, &e) == 0, "%s", e.msg);
    CHECK(r1.shot_known == 0 && r1.shot == 0);

    free(raw0.v), free(raw1.v), free(a.v), free(b.v);
    cap_remove(db);
    return check_done("test_norm_idem");
}
