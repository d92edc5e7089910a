/* signal.c — the detector signal model.
 *
 *   true(t)   = scale · L(t) · S(t) · f(θi, φi, θo, φo) · |cos θo|      [µA]
 *     L: lamp output with its per-reading noise, S: shutter transmission, f: the sample
 *     BSDF at the sample-frame angles of the four axis positions at t; true = 0 while the
 *     head shades the incident beam (shadow cone) or sits in the support column.
 *   mean      = true + dark_offset
 *   reading   = mean + N(0, σ),  σ² = (noise_floor[g]² + shot · |true|) / n,
 *               n = max(1, integ / 1 ms): floor and shot figures are per 1 ms (1 kHz
 *               bandwidth) and averaging over the integration time divides the variance.
 *   gain      = fixed, or auto: the most sensitive range with |mean| ≤ 0.9 · full_scale.
 *   clipping  = |reading| > full_scale[g] → ±full_scale[g], GN_READ_SATURATED.
 * Everything is evaluated at the reading's mid time (no smear over the integration).
 *
 * The sample edge-on to the beam (sample_theta = 90°, the holder's open position) lets the
 * unscattered beam through: the head then sees the beam itself,
 *   true(t)   = scale · L(t) · S(t) · b(ψ) / Ω_det · Ω_det = scale · L · S · b(ψ),
 * ψ the angle between the head direction and the beam's travel direction (−x), b the
 * beam's angular profile seen through the aperture: a normalised 2-D Gaussian (∫ b dΩ = 1)
 * of variance σ_beam² + r_ap²/4 (the aperture, a disk of radius r_ap = √(Ω_det/π), widens
 * it). So a scan of the direct beam integrates over solid angle to scale · L · S = P·R·Ω_det
 * (BME's "integral of the scanned unscattered beam"), and the scattered signal divided by it
 * is the DSF — whatever scale, Ω_det and the beam width are. */
#include "sim_int.h"

#include <math.h>

double gn_simi_signal(gn_sim_world *w, double t, double lamp_rel)
{
    double tr = gn_simi_shutter_tr(&w->sh, t);
    if (!(lamp_rel > 0) || !(tr > 0))
        return 0;
    double ax[GN_NAXES];
    for (int k = 0; k < GN_NAXES; k++)
        ax[k] = gn_simi_traj_pos(&w->ax[k].tr, t);
    /* Unlit when the head shades the beam or sits in the column (the same tests as
     * gn_sim_reach, written without the angle conversions: this runs per reading). */
    const gn_reach_cfg *rc = &w->cfg.model.reach;
    if (rc->column_cone > 0 && ax[GN_AX_DET2] < -90.0 + rc->column_cone)
        return 0;
    double lamp_dot = cos(ax[GN_AX_DET2] * (M_PI / 180.0)) * cos(ax[GN_AX_DET1] * (M_PI / 180.0));
    if (lamp_dot > cos(rc->shadow_cone * (M_PI / 180.0)))
        return 0;
    if (fabs(ax[GN_AX_SAMPLE_THETA] - 90.0) < 1e-6)
        return lamp_rel * tr * gn_simi_beam_profile(w, ax);
    double i[3], o[3];
    gn_geom_vectors(ax, i, o);
    double f;
    if (w->bsdf_vec) {
        f = w->bsdf_vec(w->bsdf_ctx, i, o);
    } else {
        gn_angles g;
        gn_geom_to_sample(ax, &g);
        f = w->bsdf(w->bsdf_ctx, &g);
    }
    return lamp_rel * tr * f * fabs(o[2]);
}

double gn_simi_beam_profile(const gn_sim_world *w, const double ax[GN_NAXES])
{
    const double d2r = M_PI / 180.0;
    double e = ax[GN_AX_DET2] * d2r, a = ax[GN_AX_DET1] * d2r;
    double c = -cos(e) * cos(a); /* head direction · (−x) */
    double psi = acos(fmax(-1.0, fmin(1.0, c)));
    double sb = w->cfg.model.lamp.beam_sigma * d2r;
    double var = sb * sb + w->cfg.model.det.aperture_sr / (4.0 * M_PI);
    return exp(-psi * psi / (2.0 * var)) / (2.0 * M_PI * var);
}

/* The most sensitive range whose full scale keeps 10 % headroom over |mean|. */
static int auto_gain(const gn_detector_model *dm, double mean)
{
    for (int g = dm->ngains - 1; g > 0; g--)
        if (fabs(mean) <= 0.9 * dm->full_scale[g])
            return g;
    return 0;
}

void gn_simi_electronics(gn_sim_world *w, const gn_detector_model *dm, const gn_sim_detector_cfg *dc,
                         const gn_simi_read_in *in, int *cur, gn_reading *r)
{
    double mean = in->signal + dc->dark_offset;
    int g = in->gain >= 0 ? in->gain : auto_gain(dm, mean);
    double n = fmax(1.0, in->integ / 1e-3);
    double var = (dc->noise_floor[g] * dc->noise_floor[g] + dc->shot * fabs(in->signal)) / n;
    double v = mean + sqrt(var) * gn_simi_rng_gauss(&w->rng);
    unsigned flags = 0;
    if (in->gain < 0 && g != *cur)
        flags |= GN_READ_RANGED;
    *cur = g;
    double fs = dm->full_scale[g];
    if (v > fs || v < -fs) {
        v = v > 0 ? fs : -fs;
        flags |= GN_READ_SATURATED;
    }
    r->value = v;
    r->gain = g;
    r->integ = in->integ;
    r->flags = flags;
    for (int k = 0; k < 4; k++)
        r->ax[k] = NAN;
    r->monitor = NAN;
}
