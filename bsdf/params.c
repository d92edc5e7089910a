/* params.c — the paper's parameters (kd, ksr, f0r, α_r, kst, f0t, α_t, η_i, η_o, kdt;
 * α_rx, α_ry for the anisotropic model) and the model names of params.json, split into
 * the basis' nonlinear parameters and linear coefficients; full evaluation. */
#include "internal.h"

#include <string.h>

static const char *const model_names[] = { "walter", "walter-cal", "thin", "aniso" };

int gn_model_from_name(const char *name, gn_model *m, gn_err *err)
{
    for (int k = 0; k < 4; k++)
        if (name && strcmp(name, model_names[k]) == 0) {
            *m = (gn_model)k;
            return 0;
        }
    return gn_err_set(err, GN_EINVAL, "bsdf: model \"%s\" unknown (walter, walter-cal, thin, aniso)",
                      name ? name : "(null)");
}

const char *gn_model_name(gn_model m)
{
    return (m >= GN_MODEL_WALTER && m <= GN_MODEL_ANISO) ? model_names[m] : "?";
}

/* Range check of one non-negative coefficient-like parameter. */
static int check_nonneg(double x, const char *name, gn_err *err)
{
    if (!(isfinite(x) && x >= 0.0))
        return gn_err_set(err, GN_ERANGE, "bsdf: %s = %g: need finite >= 0", name, x);
    return 0;
}

static int check_unit(double x, const char *name, gn_err *err)
{
    if (!(x >= 0.0 && x <= 1.0))
        return gn_err_set(err, GN_ERANGE, "bsdf: %s = %g: need 0 <= %s <= 1", name, x, name);
    return 0;
}

int gn_walter_init(gn_walter *m, const gn_walter_params *p, gn_err *err)
{
    int rc;
    if (!m || !p)
        return gn_err_set(err, GN_EINVAL, "bsdf: gn_walter_init: null argument");
    memset(m, 0, sizeof *m);
    if (p->model < GN_MODEL_WALTER || p->model > GN_MODEL_ANISO)
        return gn_err_set(err, GN_EINVAL, "bsdf: model %d unknown", (int)p->model);
    if ((rc = check_nonneg(p->kd, "kd", err)) || (rc = check_nonneg(p->ksr, "ksr", err)) ||
        (rc = check_unit(p->f0r, "f0r", err)) || (rc = check_nonneg(p->kdt, "kdt", err)))
        return rc;
    gn_walter_nl *nl = &m->nl;
    if (p->model == GN_MODEL_ANISO) {
        nl->tlobe = GN_TLOBE_NONE;
        nl->alpha_rx = p->alpha_rx;
        nl->alpha_ry = p->alpha_ry;
        nl->alpha_t = 1.0;
        nl->eta = 1.5;
    } else {
        if ((rc = check_nonneg(p->kst, "kst", err)) || (rc = check_unit(p->f0t, "f0t", err)))
            return rc;
        nl->alpha_rx = nl->alpha_ry = p->alpha_r;
        nl->alpha_t = p->alpha_t;
        if (p->model == GN_MODEL_THIN) {
            nl->tlobe = GN_TLOBE_THIN;
            nl->eta = 1.5; /* unused */
        } else {
            nl->tlobe = p->model == GN_MODEL_WALTER ? GN_TLOBE_WALTER : GN_TLOBE_CAL;
            if (!(isfinite(p->eta_i) && p->eta_i > 0.0 && isfinite(p->eta_o) && p->eta_o > 0.0))
                return gn_err_set(err, GN_ERANGE, "bsdf: eta_i = %g, eta_o = %g: need finite > 0",
                                  p->eta_i, p->eta_o);
            nl->eta = p->eta_o / p->eta_i;
        }
        m->c[GN_COL_T] = p->kst * (1.0 - p->f0t);
    }
    if ((rc = gn_walter_nl_check(nl, err)))
        return rc;
    m->c[GN_COL_KD] = p->kd;
    m->c[GN_COL_RA] = p->ksr * p->f0r;
    m->c[GN_COL_RB] = p->ksr * (1.0 - p->f0r);
    m->c[GN_COL_KDT] = p->kdt;
    return 0;
}

double gn_walter_value(const gn_walter *m, const double i[3], const double o[3])
{
    double col[GN_WALTER_NCOL];
    if (gn_walter_basis(&m->nl, i, o, col))
        return 0.0;
    return gn_walter_dot(m->c, col);
}

int gn_walter_eval(const gn_walter_params *p, const double i[3], const double o[3],
                   double *f, gn_err *err)
{
    gn_walter m;
    int rc = gn_walter_init(&m, p, err);
    *f = rc ? 0.0 : gn_walter_value(&m, i, o);
    return rc;
}
