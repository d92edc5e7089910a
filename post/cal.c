/* cal.c — the calibration of a run (darks, beam integrals, monitor, the instrument's shot
 * coefficient from run.meta) and its application to raw samples: the per-sample
 * arithmetic of post.h, dark subtraction, division by the interpolated incident power and
 * |cos θo|, and the uncertainty beside it. */
#include "internal.h"

#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* run.meta "instrument"."shot" → c->shot (absent: 0, shot_known 0). */
static int read_instrument(gn_store *s, gn_norm_cal *c, gn_err *e)
{
    char *meta = NULL;
    int rc = gn_store_run_meta(s, c->run, &meta, e);
    if (rc)
        return rc;
    if (!meta)
        return 0;
    json_error_t je;
    json_t *root = json_loads(meta, 0, &je);
    free(meta);
    if (!json_is_object(root)) {
        json_decref(root);
        return gn_err_set(e, GN_EFORMAT, "run %lld: run.meta is not a JSON object",
                          (long long)c->run);
    }
    json_t *shot = json_object_get(json_object_get(root, "instrument"), "shot");
    if (shot && !json_is_number(shot)) {
        json_decref(root);
        return gn_err_set(e, GN_EFORMAT, "run %lld: meta instrument.shot is not a number",
                          (long long)c->run);
    }
    if (shot) {
        c->shot = json_number_value(shot);
        c->shot_known = 1;
        if (!(c->shot >= 0 && isfinite(c->shot))) {
            json_decref(root);
            return gn_err_set(e, GN_ERANGE, "run %lld: meta instrument.shot %g must be >= 0",
                              (long long)c->run, c->shot);
        }
    }
    json_decref(root);
    return 0;
}

int gn_norm_cal_load(gn_store *s, int64_t run, gn_norm_cal **out, gn_err *e)
{
    *out = NULL;
    gn_norm_cal *c = calloc(1, sizeof *c);
    if (!c)
        return gn_err_set(e, GN_ENOMEM, "run %lld: out of memory", (long long)run);
    c->run = run;
    norm_samples dk = {0}, ref = {0}, mon = {0};
    int ndk = 0, nref = 0;
    int rc = read_instrument(s, c, e);
    if (!rc)
        rc = norm_read_kind(s, run, "dark", &dk, &ndk, e);
    if (!rc)
        rc = norm_read_kind(s, run, "reference", &ref, &nref, e);
    if (!rc)
        rc = norm_read_kind(s, run, "monitor", &mon, NULL, e);
    for (size_t k = 0; k < mon.n && !rc; k++)
        if (!isnan(mon.x[k].t) && isfinite(mon.x[k].v[0]) &&
            norm_series_push(&c->mon, mon.x[k].t, mon.x[k].v[0], 0))
            rc = gn_err_set(e, GN_ENOMEM, "run %lld: out of memory (monitor)", (long long)run);
    if (!rc)
        norm_series_sort(&c->mon);
    if (!rc && dk.n == 0)
        rc = gn_err_set(e, GN_ENOTFOUND,
                        "run %lld: no dark readings%s — the plan's dark cadence must be > 0",
                        (long long)run, ndk ? " (the dark stream is empty)" : " (no dark stream)");
    if (!rc)
        rc = norm_darks_build(c, &dk, e);
    if (!rc && ref.n == 0)
        rc = gn_err_set(e, GN_ENOTFOUND,
                        "run %lld: no reference scan (beam)%s — the plan's reference cadence "
                        "must be > 0",
                        (long long)run, nref ? " (the reference stream is empty)" : "");
    if (!rc)
        rc = norm_beams_build(c, &ref, e);
    if (!rc) {
        /* with a monitor value for every scan, P follows the monitor between references */
        c->monitor = 1;
        for (size_t k = 0; k < c->ref_m.n; k++)
            if (!(c->ref_m.p[k].v > 0))
                c->monitor = 0;
        for (size_t k = 0; k < c->ref.n && c->monitor; k++)
            c->ref.p[k].v /= c->ref_m.p[k].v;
        norm_series_sort(&c->ref);
    }
    free(dk.x);
    free(ref.x);
    free(mon.x);
    if (rc) {
        gn_norm_cal_free(c);
        return rc;
    }
    *out = c;
    return 0;
}

void gn_norm_cal_free(gn_norm_cal *c)
{
    if (!c)
        return;
    for (int g = 0; g < NORM_MAX_GAIN; g++)
        norm_series_free(&c->dark[g]);
    norm_series_free(&c->ref);
    norm_series_free(&c->ref_m);
    norm_series_free(&c->mon);
    free(c);
}

void gn_norm_cal_describe(const gn_norm_cal *c, gn_norm_report *rep)
{
    rep->run = c->run;
    rep->references = (int)c->ref.n;
    rep->darks = c->darks;
    rep->dark_gains = 0;
    for (int g = 0; g < NORM_MAX_GAIN; g++)
        rep->dark_gains += c->dark[g].n > 0;
    rep->monitor = c->monitor;
    rep->shot = c->shot;
    rep->shot_known = c->shot_known;
}

int gn_norm_cal_apply(const gn_norm_cal *c, gn_sample *x, size_t n, double *p_out, int64_t *missing,
                      int *missing_gain, gn_err *e)
{
    for (size_t k = 0; k < n; k++) {
        gn_sample *s = &x[k];
        if (isnan(s->t))
            return gn_err_set(e, GN_EFORMAT, "run %lld: stream %lld: a sample without a time (t)",
                              (long long)c->run, (long long)s->stream);
        double d, sd;
        if (!norm_dark_at(c, s->gain, s->t, &d, &sd)) {
            if (*missing == 0)
                *missing_gain = s->gain;
            (*missing)++;
            s->v[0] = s->sigma = NAN;
            continue;
        }
        double r, rs;
        size_t kr;
        norm_series_at(&c->ref, s->t, &r, &rs, &kr);
        double dis = 0; /* half the relative disagreement of the bracketing references */
        if (c->ref.n >= 2)
            dis = 0.5 * fabs(c->ref.p[kr + 1].v - c->ref.p[kr].v) / r;
        double P = r;
        if (c->monitor) {
            double m = s->monitor, ms;
            if (isnan(m)) {
                if (c->mon.n == 0)
                    return gn_err_set(e, GN_ENOTFOUND,
                                      "run %lld: stream %lld: a sample at t = %.17g s has no "
                                      "monitor value and the monitor stream is empty",
                                      (long long)c->run, (long long)s->stream, s->t);
                norm_series_at(&c->mon, s->t, &m, &ms, NULL);
            }
            P *= m;
        }
        if (p_out)
            p_out[k] = P;
        double cz = fabs(cos(s->theta * (M_PI / 180)));
        if (cz < 1e-9) {
            s->v[0] = s->sigma = NAN;
            continue;
        }
        double y = s->v[0] - d;
        double var = norm_read_var(c, sd, y, s->integ);
        double dsf = y / P;
        s->v[0] = dsf / cz;
        s->sigma = sqrt(var / (P * P) + dsf * dsf * (rs * rs + dis * dis)) / cz;
    }
    return 0;
}
