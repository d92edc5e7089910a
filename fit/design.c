/* design.c — what a variant fits on a given data set (notes §1, §4): the linear columns
 * as combinations of the bsdf basis (kd, a = ksr·f0r, b = ksr·(1−f0r), t = kst·(1−f0t),
 * kdt; with f0r fixed, a and b merge into one ksr column), the nonlinear parameters
 * (αr with reflection data, αt and η with transmission data; the thin lobe has no η),
 * their bounds, and the test that decides whether the data can determine f0r. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

static gn_tlobe tlobe_of(gn_fit_variant v)
{
    return v == GN_FIT_CAL ? GN_TLOBE_CAL : v == GN_FIT_THIN ? GN_TLOBE_THIN : GN_TLOBE_WALTER;
}

void gn_design_init(gn_design *g, gn_fit_variant v, const gn_fit_data *d, const gn_fit_opts *o,
                    int f0r_fixed)
{
    memset(g, 0, sizeof *g);
    g->variant = v;
    g->tlobe = tlobe_of(v);
    for (size_t k = 0; k < d->ngroups; k++) {
        if (d->groups[k].n == 0)
            continue;
        if (d->groups[k].hemisphere == 'r')
            g->has_r = 1;
        else
            g->has_t = 1;
    }
    g->f0r_fixed = f0r_fixed;
    g->f0r = o->f0r_fixed;
    int j = 0;
    if (g->has_r) {
        g->col_fp[j] = GN_FP_KD;
        g->map[j++][GN_COL_KD] = 1.0;
        if (f0r_fixed) {
            g->col_fp[j] = GN_FP_A; /* holds ksr */
            g->map[j][GN_COL_RA] = g->f0r;
            g->map[j++][GN_COL_RB] = 1.0 - g->f0r;
        } else {
            g->col_fp[j] = GN_FP_A;
            g->map[j++][GN_COL_RA] = 1.0;
            g->col_fp[j] = GN_FP_B;
            g->map[j++][GN_COL_RB] = 1.0;
        }
    }
    if (g->has_t) {
        g->col_fp[j] = GN_FP_T;
        g->map[j++][GN_COL_T] = 1.0;
        if (o->kdt != 0) {
            g->col_fp[j] = GN_FP_KDT;
            g->map[j++][GN_COL_KDT] = 1.0;
        }
    }
    g->ncol = j;
    g->lo[0] = g->lo[1] = o->alpha_min;
    g->hi[0] = g->hi[1] = o->alpha_max;
    g->lo[2] = o->eta_min;
    g->hi[2] = o->eta_max;
    g->theta_fixed[0] = g->theta_fixed[1] = 0.1;
    g->theta_fixed[2] = 1.5;
    g->nth = 0;
    if (g->has_r)
        g->th_fp[g->nth++] = GN_FP_ALPHA_R;
    if (g->has_t) {
        g->th_fp[g->nth++] = GN_FP_ALPHA_T;
        if (g->tlobe != GN_TLOBE_THIN)
            g->th_fp[g->nth++] = GN_FP_ETA;
    }
}

void gn_design_theta(const gn_design *g, const double *th, double full[3])
{
    memcpy(full, g->theta_fixed, 3 * sizeof(double));
    for (int k = 0; k < g->nth; k++)
        full[g->th_fp[k]] = th[k];
}

void gn_design_nl(const gn_design *g, const double full[3], gn_walter_nl *nl)
{
    nl->tlobe = g->tlobe;
    nl->alpha_rx = nl->alpha_ry = full[0];
    nl->alpha_t = full[1];
    nl->eta = full[2];
}

void gn_design_cols(const gn_design *g, const gn_walter_nl *nl, const double i[3],
                    const double o[3], double *cols)
{
    double b[GN_WALTER_NCOL];
    gn_walter_basis(nl, i, o, b);
    for (int j = 0; j < g->ncol; j++) {
        double v = 0.0;
        for (int k = 0; k < GN_WALTER_NCOL; k++)
            if (g->map[j][k] != 0.0)
                v += g->map[j][k] * b[k];
        cols[j] = v;
    }
}

void gn_design_coef(const gn_design *g, const double *c, double coef[GN_WALTER_NCOL])
{
    for (int k = 0; k < GN_WALTER_NCOL; k++) {
        coef[k] = 0.0;
        for (int j = 0; j < g->ncol; j++)
            coef[k] += g->map[j][k] * c[j];
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int gn_design_has_grazing(const gn_fit_data *d)
{
    /* group medians of y (reflection groups) */
    double *med = calloc(d->ngroups ? d->ngroups : 1, sizeof *med);
    double *buf = malloc((d->n ? d->n : 1) * sizeof *buf);
    if (!med || !buf) {
        free(med);
        free(buf);
        return 1; /* cannot tell: do not fix f0r */
    }
    for (size_t g = 0; g < d->ngroups; g++) {
        if (d->groups[g].hemisphere != 'r')
            continue;
        size_t m = 0;
        for (size_t j = 0; j < d->n; j++)
            if (d->s[j].group == (int)g && !d->s[j].held)
                buf[m++] = d->s[j].y;
        if (m) {
            qsort(buf, m, sizeof *buf, cmp_double);
            med[g] = buf[m / 2];
        }
    }
    size_t count = 0;
    for (size_t j = 0; j < d->n; j++) {
        const gn_fit_sample *x = &d->s[j];
        if (x->held || d->groups[x->group].hemisphere != 'r')
            continue;
        double h[3] = {x->i[0] + x->o[0], x->i[1] + x->o[1], x->i[2] + x->o[2]};
        double n = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
        if (!(n > 0))
            continue;
        double cd = (x->i[0] * h[0] + x->i[1] * h[1] + x->i[2] * h[2]) / n;
        if (cd < 0.5 && x->y > 2.0 * med[x->group] && x->y > 0) /* θd > 60° */
            count++;
    }
    free(med);
    free(buf);
    return count >= 10;
}
