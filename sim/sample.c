/* sample.c — the simulated sample: a bsdf/ model (Walter physical or RADIANCE-cal form,
 * thin sheet, anisotropic GGX) with parameters from the [sample] config section, or an
 * LBNL/RADIANCE XML BSDF file (`xml = PATH`: tensor tree or Klems, read by bsdf/ and
 * queried as RADIANCE's bsdfquery would, in the file's frame — pab-opto φ + 90°), seen by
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
    char xml_path[4096]; /* "": the model */
    gn_bxml *xml;        /* loaded by gn_sim_sample_ready */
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

static void drop_xml(gn_sim_sample *s)
{
    if (s->xml) {
        gn_bxml_free(s->xml);
        free(s->xml);
        s->xml = NULL;
    }
}

void gn_sim_sample_free(gn_sim_sample *s)
{
    if (s)
        drop_xml(s);
    free(s);
}

int gn_sim_sample_kv(void *ctx, const char *key, const char *value, gn_err *e)
{
    gn_sim_sample *s = ctx;
    s->ready = 0;
    if (strcmp(key, "model") == 0)
        return gn_model_from_name(value, &s->p.model, e);
    if (strcmp(key, "xml") == 0) {
        if (!*value || strlen(value) >= sizeof s->xml_path)
            return gn_err_set(e, GN_EINVAL, "sample xml = '%s': expected a file path", value);
        snprintf(s->xml_path, sizeof s->xml_path, "%s", value);
        return 0;
    }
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
                      "sample: unknown key '%s' (model, xml, kd, ksr, f0r, alpha_r, alpha_rx, "
                      "alpha_ry, kst, f0t, alpha_t, eta, eta_i, eta_o, kdt)",
                      key);
}

int gn_sim_sample_ready(gn_sim_sample *s, gn_err *e)
{
    drop_xml(s);
    int rc = 0;
    if (s->xml_path[0]) {
        if (!(s->xml = malloc(sizeof *s->xml)))
            return gn_err_set(e, GN_ENOMEM, "sample: out of memory");
        gn_bxml_init(s->xml, GN_BXML_TT3);
        rc = gn_bxml_read(s->xml_path, s->xml, e);
        if (rc) {
            free(s->xml);
            s->xml = NULL;
        }
    } else {
        rc = gn_walter_init(&s->m, &s->p, e);
    }
    s->ready = rc == 0;
    return rc;
}

/* The XML file's value for sample-frame (pab-opto) vectors: its frame is RADIANCE's,
 * φ + 90° (upphi 0). */
static double xml_value(const gn_sim_sample *s, const double i[3], const double o[3])
{
    double a[3] = {-i[1], i[0], i[2]}, b[3] = {-o[1], o[0], o[2]};
    return gn_bxml_eval(s->xml, a, b);
}

double gn_sim_sample_bsdf(void *ctx, const gn_angles *a)
{
    const gn_sim_sample *s = ctx;
    if (!s->ready)
        return 0;
    double i[3], o[3];
    gn_dir_from_pab(a->theta_i, a->phi_i, i);
    gn_dir_from_pab(a->theta_o, a->phi_o, o);
    return s->xml ? xml_value(s, i, o) : gn_walter_value(&s->m, i, o);
}

double gn_sim_sample_bsdf_vec(void *ctx, const double i[3], const double o[3])
{
    const gn_sim_sample *s = ctx;
    if (!s->ready)
        return 0;
    return s->xml ? xml_value(s, i, o) : gn_walter_value(&s->m, i, o);
}

int gn_sim_sample_transmits(const gn_sim_sample *s)
{
    if (s->xml)
        return s->xml->has[GN_PART_TF] || s->xml->has[GN_PART_TB];
    return s->p.kdt > 0 || (s->p.model != GN_MODEL_ANISO && s->p.kst * (1 - s->p.f0t) > 0);
}

void gn_sim_sample_describe(const gn_sim_sample *s, char *buf, size_t n)
{
    const gn_walter_params *p = &s->p;
    if (s->xml_path[0])
        snprintf(buf, n, "xml %s", s->xml_path);
    else if (p->model == GN_MODEL_ANISO)
        snprintf(buf, n, "%s kd=%g ksr=%g f0r=%g alpha_rx=%g alpha_ry=%g kdt=%g",
                 gn_model_name(p->model), p->kd, p->ksr, p->f0r, p->alpha_rx, p->alpha_ry, p->kdt);
    else
        snprintf(buf, n, "%s kd=%g ksr=%g f0r=%g alpha_r=%g kst=%g f0t=%g alpha_t=%g eta=%g kdt=%g",
                 gn_model_name(p->model), p->kd, p->ksr, p->f0r, p->alpha_r, p->kst, p->f0t,
                 p->alpha_t, p->eta_o / p->eta_i, p->kdt);
}
