/* flags.c — the fit's diagnostics (notes §8: at-bound parameters mean model mismatch):
 * nonlinear parameters at a bound, f0r undetermined or at 0/1, α below pbrt's specular
 * threshold, lobes narrower than the angular resolution, anisotropy (a cos 2φh / sin 2φh
 * term in the peak's log residuals, which an isotropic lobe cannot absorb), residual
 * structure (neighbouring log residuals correlated: the model misses a shape, noise would
 * not correlate), and a singular final Jacobian. Each flag leaves a note with its numbers. */
#include "internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const flag_names[] = {"at_bound",         "f0r_undetermined",
                                         "anisotropy",       "below_resolution",
                                         "residual_structure", "rank_deficient",
                                         "small_alpha",      "f0r_at_bound"};

const char *gn_fit_flag_name(unsigned bit)
{
    for (int k = 0; k < 8; k++)
        if (bit == (1u << k))
            return flag_names[k];
    return "?";
}

void gn_flag_note(gn_fit_result *r, unsigned flag, const char *fmt, ...)
{
    r->flags |= flag;
    if (r->nnotes >= GN_FIT_MAX_NOTES)
        return;
    char *dst = r->notes[r->nnotes++];
    int n = snprintf(dst, sizeof r->notes[0], "%s: ", gn_fit_flag_name(flag));
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(dst + n, sizeof r->notes[0] - (size_t)n, fmt, ap);
    va_end(ap);
}

static void bounds(gn_fit_result *r, const gn_design *g)
{
    for (int k = 0; k < g->nth; k++) {
        int fp = g->th_fp[k];
        double x = r->p[fp], lo = g->lo[fp], hi = g->hi[fp];
        int at_lo, at_hi;
        if (fp == GN_FP_ETA) {
            at_lo = x - lo < 1e-3 * (hi - lo);
            at_hi = hi - x < 1e-3 * (hi - lo);
        } else {
            at_lo = log(x / lo) < 5e-3;
            at_hi = log(hi / x) < 5e-3;
        }
        if (at_lo || at_hi)
            gn_flag_note(r, GN_FLAG_AT_BOUND, "%s = %.6g at its %s bound %.6g (model mismatch?)",
                         gn_fit_param_name(fp), x, at_lo ? "lower" : "upper", at_lo ? lo : hi);
        if (fp != GN_FP_ETA && x < 1e-3)
            gn_flag_note(r, GN_FLAG_SMALL_ALPHA, "%s = %.3g < 1e-3 (pbrt-v4 treats it as "
                         "specular, Mitsuba clamps at 1e-4)", gn_fit_param_name(fp), x);
    }
    if (g->has_r && g->f0r_fixed)
        gn_flag_note(r, GN_FLAG_F0R_UNDETERMINED, "no reflection data above the diffuse level "
                     "at θd > 60°: f0r fixed to %.3g, ksr fitted", g->f0r);
    else if (g->has_r && r->params.ksr > 0 &&
             (r->p[GN_FP_A] == 0.0 || r->p[GN_FP_B] == 0.0))
        gn_flag_note(r, GN_FLAG_F0R_AT_BOUND, "f0r = %.3g at a bound of [0, 1]", r->params.f0r);
}

/* Angle between two unit vectors, radians. */
static double angle(const double a[3], const double b[3])
{
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]),
                 a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Finest sampling at a peak: the smallest, over the groups of a hemisphere, of the spacing
 * (degrees) from the group's brightest sample to its nearest neighbour. */
static double peak_spacing(const gn_fit_data *d, int hemisphere)
{
    double sp[256];
    int n = 0;
    for (size_t g = 0; g < d->ngroups && n < 256; g++) {
        if (d->groups[g].hemisphere != hemisphere)
            continue;
        long jb = -1;
        for (size_t j = 0; j < d->n; j++)
            if (d->s[j].group == (int)g && (jb < 0 || d->s[j].y > d->s[jb].y))
                jb = (long)j;
        if (jb >= 0 && d->s[jb].nn >= 0)
            sp[n++] = angle(d->s[jb].o, d->s[d->s[jb].nn].o) * (180.0 / M_PI);
    }
    if (!n)
        return 0;
    qsort(sp, (size_t)n, sizeof *sp, cmp_double);
    return sp[0];
}

static void resolution(gn_fit_result *r, const gn_design *g, const gn_fit_data *d,
                       const gn_fit_opts *o)
{
    const double k = 0.644 * (180.0 / M_PI); /* D at half maximum: tan θh = 0.644 α */
    r->halfwidth_r_deg = g->has_r ? 2.0 * k * r->p[GN_FP_ALPHA_R] : NAN;
    if (g->has_t)
        r->halfwidth_t_deg = g->tlobe == GN_TLOBE_THIN
                                 ? 2.0 * k * r->p[GN_FP_ALPHA_T]
                                 : k * r->p[GN_FP_ALPHA_T] * (1.0 - 1.0 / r->p[GN_FP_ETA]);
    else
        r->halfwidth_t_deg = NAN;
    double res_r = fmax(o->resolution_deg, peak_spacing(d, 'r'));
    double res_t = fmax(o->resolution_deg, peak_spacing(d, 't'));
    r->resolution_deg = fmax(res_r, res_t);
    if (g->has_r && r->halfwidth_r_deg < res_r)
        gn_flag_note(r, GN_FLAG_BELOW_RESOLUTION, "reflection lobe half-width %.3g° < "
                     "resolution %.3g°: alpha_r is resolution-limited", r->halfwidth_r_deg, res_r);
    if (g->has_t && r->halfwidth_t_deg < res_t)
        gn_flag_note(r, GN_FLAG_BELOW_RESOLUTION, "transmission lobe half-width %.3g° < "
                     "resolution %.3g°: alpha_t, eta are resolution-limited",
                     r->halfwidth_t_deg, res_t);
}

/* Weighted fit u ≈ β0 + β1 cos 2φh + β2 sin 2φh over the reflection peak samples. */
static void anisotropy(gn_fit_result *r, const gn_fit_data *d)
{
    double A[9] = {0}, b[3] = {0}, uu = 0, wsum = 0, w2sum = 0;
    size_t n = 0;
    double floor_ = r->model.c[GN_COL_KD] / M_PI;
    for (size_t j = 0; j < d->n; j++) {
        const gn_fit_sample *x = &d->s[j];
        if (x->held || x->i[2] * x->o[2] <= 0)
            continue;
        double h[3] = {x->i[0] + x->o[0], x->i[1] + x->o[1], x->i[2] + x->o[2]};
        double t2 = h[0] * h[0] + h[1] * h[1];
        if (!(t2 > 1e-12 * (t2 + h[2] * h[2])) || !(x->y > 4.0 * floor_ + 1e-300))
            continue;
        double f = gn_walter_value(&r->model, x->i, x->o), c = fabs(x->i[2]);
        double u = gn_logt(c, x->y) - gn_logt(c, f);
        double v[3] = {1.0, (h[0] * h[0] - h[1] * h[1]) / t2, 2.0 * h[0] * h[1] / t2};
        for (int p = 0; p < 3; p++) {
            b[p] += x->w * v[p] * u;
            for (int q = 0; q < 3; q++)
                A[p * 3 + q] += x->w * v[p] * v[q];
        }
        uu += x->w * u * u;
        wsum += x->w;
        w2sum += x->w * x->w;
        n++;
    }
    r->anisotropy = 0;
    if (n < 50 || gn_spd_inverse(3, A) != 0)
        return;
    double beta[3];
    for (int p = 0; p < 3; p++)
        beta[p] = A[p * 3] * b[0] + A[p * 3 + 1] * b[1] + A[p * 3 + 2] * b[2];
    double amp = sqrt(beta[1] * beta[1] + beta[2] * beta[2]);
    double explained = beta[0] * b[0] + beta[1] * b[1] + beta[2] * b[2];
    /* Var(β) ≈ σ²·w̄·(VᵀWV)⁻¹ with σ² the weighted residual variance, w̄ = Σw²/Σw */
    double s2 = fmax(0.0, (uu - explained) / wsum);
    double se = sqrt(s2 * (w2sum / wsum) * 0.5 * (A[4] + A[8]));
    r->anisotropy = amp;
    /* the log units of the amplitude: 0.05 is a 5 % azimuthal modulation of the peak */
    if (amp > 0.05 && amp > 5.0 * se)
        gn_flag_note(r, GN_FLAG_ANISOTROPY, "peak residuals vary as cos/sin 2φh with amplitude "
                     "%.3g (log units, ±%.2g over %zu samples): the sample is anisotropic",
                     amp, se, n);
}

static void structure(gn_fit_result *r, const gn_fit_data *d)
{
    double num = 0, den = 0;
    size_t n = 0;
    for (size_t j = 0; j < d->n; j++) {
        const gn_fit_sample *x = &d->s[j];
        if (x->held || x->nn < 0)
            continue;
        const gn_fit_sample *z = &d->s[x->nn];
        double cx = fabs(x->i[2]), cz = fabs(z->i[2]);
        double ux = gn_logt(cx, x->y) - gn_logt(cx, gn_walter_value(&r->model, x->i, x->o));
        double uz = gn_logt(cz, z->y) - gn_logt(cz, gn_walter_value(&r->model, z->i, z->o));
        num += x->w * ux * uz;
        den += x->w * ux * ux;
        n++;
    }
    r->residual_corr = n > 100 && den > 0 ? num / den : NAN;
    /* noise does not correlate between neighbours; a missing lobe shape does */
    if (r->residual_corr > 0.5)
        gn_flag_note(r, GN_FLAG_RESIDUAL_STRUCTURE, "neighbouring log residuals correlate "
                     "(%.2f > 0.5): the model misses a shape in the data", r->residual_corr);
}

void gn_flags_eval(gn_fit_result *r, const gn_design *g, const gn_fit_data *d,
                   const gn_fit_opts *o)
{
    bounds(r, g);
    resolution(r, g, d, o);
    if (g->has_r)
        anisotropy(r, d);
    structure(r, d);
    if (!(r->rcond > 1e-13))
        gn_flag_note(r, GN_FLAG_RANK_DEFICIENT, "final Jacobian near singular (rcond %.2g): "
                     "no standard errors", r->rcond);
}
