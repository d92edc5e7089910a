/* data.c — the fit's sample set: groups (incident direction × hemisphere), samples as
 * unit-vector pairs with BSDF values, and the bookkeeping of what was dropped and why
 * (non-finite values, wrong side, grazing cut). Zeros and negatives are kept: after dark
 * subtraction they carry the noise floor, and dropping them biases it. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

void gn_fit_data_init(gn_fit_data *d)
{
    memset(d, 0, sizeof *d);
}

void gn_fit_data_free(gn_fit_data *d)
{
    if (!d)
        return;
    free(d->s);
    free(d->groups);
    memset(d, 0, sizeof *d);
}

int gn_fit_data_group(gn_fit_data *d, double theta_i, double phi_i, int hemisphere, int *gid,
                      gn_err *e)
{
    if (!isfinite(theta_i) || !isfinite(phi_i) || theta_i < 0 || theta_i > 180 ||
        theta_i == 90 || (hemisphere != 'r' && hemisphere != 't'))
        return gn_err_set(e, GN_EINVAL, "fit: incident direction (%g, %g) hemisphere '%c': "
                          "need 0 ≤ θi ≤ 180, θi ≠ 90, 'r' or 't'", theta_i, phi_i,
                          hemisphere ? hemisphere : '?');
    for (size_t k = 0; k < d->ngroups; k++)
        if (d->groups[k].theta_i == theta_i && d->groups[k].phi_i == phi_i &&
            d->groups[k].hemisphere == hemisphere) {
            *gid = (int)k;
            return 0;
        }
    if (d->ngroups == d->gcap) {
        size_t cap = d->gcap ? 2 * d->gcap : 16;
        gn_fit_group *g = realloc(d->groups, cap * sizeof *g);
        if (!g)
            return gn_err_set(e, GN_ENOMEM, "fit: out of memory (groups)");
        d->groups = g;
        d->gcap = cap;
    }
    d->groups[d->ngroups] = (gn_fit_group){theta_i, phi_i, hemisphere, 0};
    *gid = (int)d->ngroups++;
    return 0;
}

int gn_fit_data_add(gn_fit_data *d, int gid, double theta_o, double phi_o, double value,
                    gn_fit_quantity q, gn_err *e)
{
    if (gid < 0 || (size_t)gid >= d->ngroups)
        return gn_err_set(e, GN_EINVAL, "fit: group %d does not exist", gid);
    gn_fit_group *g = &d->groups[gid];
    if (!isfinite(theta_o) || !isfinite(phi_o) || !isfinite(value)) {
        d->dropped_nonfinite++;
        return 0;
    }
    double i[3], o[3];
    gn_dir_from_pab(g->theta_i, g->phi_i, i);
    gn_dir_from_pab(theta_o, phi_o, o);
    double side = i[2] * o[2];
    if (!(side != 0.0) || (g->hemisphere == 'r') != (side > 0.0)) {
        d->dropped_side++;
        return 0;
    }
    if (q == GN_FIT_DSF)
        value /= fabs(o[2]);
    if (d->n == d->cap) {
        size_t cap = d->cap ? 2 * d->cap : 4096;
        gn_fit_sample *s = realloc(d->s, cap * sizeof *s);
        if (!s)
            return gn_err_set(e, GN_ENOMEM, "fit: out of memory (%zu samples)", cap);
        d->s = s;
        d->cap = cap;
    }
    gn_fit_sample *x = &d->s[d->n++];
    memcpy(x->i, i, sizeof i);
    memcpy(x->o, o, sizeof o);
    x->y = value;
    x->w = 1.0;
    x->group = gid;
    x->nn = -1;
    x->held = 0;
    g->n++;
    if (value < 0)
        d->negatives++;
    return 0;
}

/* Angle from the normal on the direction's own side, degrees. */
static double polar_own_side(const double v[3])
{
    return acos(fmin(1.0, fabs(v[2]))) * (180.0 / M_PI);
}

void gn_fit_data_cut_grazing(gn_fit_data *d, double theta_max_deg)
{
    if (!(theta_max_deg < 90.0))
        return;
    size_t k = 0;
    for (size_t j = 0; j < d->n; j++) {
        gn_fit_sample *x = &d->s[j];
        if (polar_own_side(x->i) > theta_max_deg || polar_own_side(x->o) > theta_max_deg) {
            d->groups[x->group].n--;
            d->dropped_grazing++;
            continue;
        }
        d->s[k++] = *x;
    }
    d->n = k;
    for (size_t j = 0; j < d->n; j++)
        d->s[j].nn = -1; /* indices moved: the weights must be redone */
}

size_t gn_fit_data_hold_out(gn_fit_data *d, double fraction, uint64_t seed)
{
    size_t held = 0;
    for (size_t j = 0; j < d->n; j++) {
        d->s[j].held = fraction > 0 && gn_hash_u01(j, seed) < fraction;
        held += d->s[j].held;
    }
    return held;
}
