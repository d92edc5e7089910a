/* sample.c — the simulated sample: a bsdf/ model (Walter physical or RADIANCE-cal form,
 * thin sheet, anisotropic GGX) with parameters from the [sample] config section, seen by
 * the simulated detector through the gn_sim_bsdf_fn callback. */
#include "bsdf.h"
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct gn_sim_sample {
    gn_walter_params p;
    gn_walter m;
    int ready;
};

gn_sim_sample *gn_sim_sample_new(void)
{
    gn_sim_sample *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    s->p = (gn_walter_params){.model = GN_MODEL_WALTER,
                              .kd = 0.02,
                              .ksr = 0.9,
                              .f0r = 0.04,
                              .alpha_r = 0.08,
                              .alpha_rx = 0.08,
                              .alpha_ry = 0.08,
                              .kst = 0.85,
                              .f0t = 0.04,
                              .alpha_t = 0.15,
                              .eta_i = 1.0,
                              .eta_o = 1.5,
                              .kdt = 0.0};
    return s;
}

void gn_sim_sample_free(gn_sim_sample *s)
{
    free(s);
}

int gn_sim_sample_kv(void *ctx, const char *key, const char *value, gn_err *e)
{
    gn_sim_sample *s = ctx;
    s->ready = 0;
    if (strcmp(key, "model") == 0)
        return gn_model_from_name(value, &s->p.model, e);
    struct {
        const char *name;
        double *dst;
    } num[] = {
        {"kd", &s->p.kd},           {"ksr", &s->p.ksr},           {"f0r", &s->p.f0r},
        {"alpha_r", &s->p.alpha_r}, {"alpha_rx", &s->p.alpha_rx}, {"alpha_ry", &s->p.alpha_ry},
        {"kst", &s->p.kst},         {"f0t", &s->p.f0t},           {"alpha_t", &s->p.alpha_t},
        {"eta", &s->p.eta_o},       {"eta_i", &s->p.eta_i},       {"eta_o", &s->p.eta_o},
        {"kdt", &s->p.kdt}};
    for (size_t k = 0; k < sizeof num / sizeof num[0]; k++) {
        if (strcmp(key, num[k].name) != 0)
            continue;
        char *end;
        double v = strtod(value, &end);
        if (end == value || *end || !isfinite(v))
            return gn_err_set(e, GN_EINVAL, "sample %s = '%s': expected a number", key, value);
        *num[k].dst = v;
        if (strcmp(key, "eta") == 0)
            s->p.eta_i = 1.0;
        return 0;
    }
    return gn_err_set(e, GN_EINVAL,
                      "sample: unknown key '%s' (model, kd, ksr, f0r, alpha_r, alpha_rx, "
                      "alpha_ry, kst, f0t, alpha_t, eta, eta_i, eta_o, kdt)",
                      key);
}

int gn_sim_sample_ready(gn_sim_sample *s, gn_err *e)
{
    int rc = gn_walter_init(&s->m, &s->p, e);
    s->ready = rc == 0;
    return rc;
}

double gn_sim_sample_bsdf(void *ctx, const gn_angles *a)
{
    const gn_sim_sample *s = ctx;
    if (!s->ready)
        return 0;
    double i[3], o[3];
    gn_dir_from_pab(a->theta_i, a->phi_i, i);
    gn_dir_from_pab(a->theta_o, a->phi_o, o);
    return gn_walter_value(&s->m, i, o);
}

double gn_sim_sample_bsdf_vec(void *ctx, const double i[3], const double o[3])
{
    const gn_sim_sample *s = ctx;
    return s->ready ? gn_walter_value(&s->m, i, o) : 0;
}

int gn_sim_sample_transmits(const gn_sim_sample *s)
{
    return s->p.kdt > 0 || (s->p.model != GN_MODEL_ANISO && s->p.kst * (1 - s->p.f0t) > 0);
}

void gn_sim_sample_describe(const gn_sim_sample *s, char *buf, size_t n)
{
    const gn_walter_params *p = &s->p;
    if (p->model == GN_MODEL_ANISO)
        snprintf(buf, n, "%s kd=%g ksr=%g f0r=%g alpha_rx=%g alpha_ry=%g kdt=%g",
                 gn_model_name(p->model), p->kd, p->ksr, p->f0r, p->alpha_rx, p->alpha_ry, p->kdt);
    else
        snprintf(buf, n, "%s kd=%g ksr=%g f0r=%g alpha_r=%g kst=%g f0t=%g alpha_t=%g eta=%g kdt=%g",
                 gn_model_name(p->model), p->kd, p->ksr, p->f0r, p->alpha_r, p->kst, p->f0t,
                 p->alpha_t, p->eta_o / p->eta_i, p->kdt);
}
