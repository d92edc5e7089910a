/* model.c — the built-in pgII-like instrument model (figures and their sources in
 * notes/pgii.md), its consistency check, and the one table of the instrument's eight
 * devices. */
#include "instrument.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const gn_instr_device gn_instr_devices[GN_INSTR_NDEVICES] = {
    {"sample_theta", GN_DEV_AXIS, "sim-axis", 0},
    {"sample_phi", GN_DEV_AXIS, "sim-axis", 0},
    {"det_axis1", GN_DEV_AXIS, "sim-axis", 0},
    {"det_axis2", GN_DEV_AXIS, "sim-axis", 0},
    {GN_INSTR_SOURCE, GN_DEV_SOURCE, "sim-source", 0},
    {GN_INSTR_SHUTTER, GN_DEV_SHUTTER, "sim-shutter", 0},
    {GN_INSTR_DETECTOR, GN_DEV_DETECTOR, "sim-detector", 0},
    {GN_INSTR_MONITOR, GN_DEV_MONITOR, "sim-monitor", 1},
};

const gn_instr_device *gn_instr_device_find(const char *name)
{
    for (int k = 0; k < GN_INSTR_NDEVICES; k++)
        if (strcmp(gn_instr_devices[k].name, name) == 0)
            return &gn_instr_devices[k];
    return NULL;
}

static void axis(gn_axis_model *a, double vmax, double amax, double settle, double lo, double hi,
                 double margin, double home_time, double home)
{
    a->vmax = vmax;
    a->amax = amax;
    a->settle = settle;
    a->soft_lo = lo;
    a->soft_hi = hi;
    a->hard_lo = lo - margin;
    a->hard_hi = hi + margin;
    a->home_time = home_time;
    a->start_pos = home;
    a->home_pos = home;
}

static void zone(gn_reach_cfg *r, const char *name, double az_lo, double az_hi, double el_lo,
                 double el_hi)
{
    gn_zone *z = &r->zones[r->nzones++];
    z->az_lo = az_lo;
    z->az_hi = az_hi;
    z->el_lo = el_lo;
    z->el_hi = el_hi;
    snprintf(z->name, sizeof z->name, "%s", name);
}

void gn_instr_model_default(gn_instr_model *m)
{
    memset(m, 0, sizeof *m);
    /* Head on a ≈0.85 m arm at ≈3 m/s: 3 / 0.85 rad/s ≈ 200 deg/s. The sample mount is
     * heavy: slow, with a long settle. Home: sample at normal incidence, head opposite
     * the lamp (det_axis1 = 180, the transmission peak), in the horizontal plane. */
    axis(&m->axis[GN_AX_SAMPLE_THETA], 30, 60, 2.0, 0, 180, 5, 10, 0);
    axis(&m->axis[GN_AX_SAMPLE_PHI], 30, 60, 2.0, -360, 360, 5, 10, 0);
    axis(&m->axis[GN_AX_DET1], 200, 2000, 0.05, 0, 360, 2, 3, 180);
    axis(&m->axis[GN_AX_DET2], 200, 2000, 0.05, -90, 90, 2, 3, 0);

    m->lamp.warmup_tau = 300;
    m->lamp.warm_band = 0.005;
    m->lamp.standby = 0.3;
    m->lamp.beam_sigma = 1.0; /* a collimated lamp beam of about 2° FWHM·(1/1.18) */

    /* Six decades of photodiode ranges: 1e3 µA … 1e-2 µA full scale. */
    static const double fs[6] = {1e3, 1e2, 10, 1, 0.1, 0.01};
    m->det.ngains = 6;
    for (int g = 0; g < 6; g++)
        m->det.full_scale[g] = fs[g];
    m->det.rate_hz = 1000;
    /* A 6.4 mm aperture at 0.8 m: π·(3.2/800)² ≈ 5e-5 sr. */
    m->det.aperture_sr = 5e-5;

    m->reach.shadow_cone = 6.5;
    m->reach.max_theta_o = 85;
    m->reach.column_cone = 10;
    /* The source optics at the lamp (az 0): one box across the wrap, stored as two. */
    zone(&m->reach, "source_optics", 355, 360, -5, 5);
    zone(&m->reach, "source_optics", 0, 5, -5, 5);

    m->shutter_time = 0.2;
}

static int bad(gn_err *e, const char *what, const char *key, double v, const char *need)
{
    return gn_err_set(e, GN_ERANGE, "%s: %s = %g: %s", what, key, v, need);
}

static int check_axis(const gn_axis_model *a, const char *name, gn_err *e)
{
    char what[64];
    snprintf(what, sizeof what, "[axis.%s]", name);
    const double vals[] = {a->vmax,    a->amax,    a->settle,    a->soft_lo,   a->soft_hi,
                           a->hard_lo, a->hard_hi, a->home_time, a->start_pos, a->home_pos};
    for (size_t k = 0; k < sizeof vals / sizeof vals[0]; k++)
        if (!isfinite(vals[k]))
            return gn_err_set(e, GN_ERANGE, "%s: a value is not finite", what);
    if (!(a->vmax > 0))
        return bad(e, what, "vmax", a->vmax, "must be > 0");
    if (!(a->amax > 0))
        return bad(e, what, "amax", a->amax, "must be > 0");
    if (a->settle < 0)
        return bad(e, what, "settle", a->settle, "must be >= 0");
    if (a->home_time < 0)
        return bad(e, what, "home_time", a->home_time, "must be >= 0");
    if (!(a->soft_lo < a->soft_hi))
        return bad(e, what, "soft_lo", a->soft_lo, "must be below soft_hi");
    if (!(a->hard_lo < a->hard_hi))
        return bad(e, what, "hard_lo", a->hard_lo, "must be below hard_hi");
    if (a->home_pos < a->soft_lo || a->home_pos > a->soft_hi || a->home_pos < a->hard_lo ||
        a->home_pos > a->hard_hi)
        return bad(e, what, "home_pos", a->home_pos, "must be inside the soft and hard limits");
    if (a->start_pos < a->hard_lo || a->start_pos > a->hard_hi)
        return bad(e, what, "start_pos", a->start_pos, "must be inside the hard limits");
    return 0;
}

static int check_det(const gn_detector_model *d, gn_err *e)
{
    if (d->ngains < 1 || d->ngains > GN_MAX_GAINS)
        return gn_err_set(e, GN_ERANGE, "[detector]: %d gain ranges (need 1..%d)", d->ngains,
                          GN_MAX_GAINS);
    for (int g = 0; g < d->ngains; g++) {
        if (!(d->full_scale[g] > 0) || !isfinite(d->full_scale[g]))
            return bad(e, "[detector]", "full_scale", d->full_scale[g], "must be > 0");
        if (g > 0 && !(d->full_scale[g] < d->full_scale[g - 1]))
            return bad(e, "[detector]", "full_scale", d->full_scale[g],
                       "ranges must descend (least sensitive first)");
    }
    if (!(d->rate_hz > 0) || !(d->rate_hz <= 1e6))
        return bad(e, "[detector]", "rate_hz", d->rate_hz, "must be in (0, 1e6]");
    return 0;
}

static int check_lamp(const gn_lamp_model *l, gn_err *e)
{
    if (!(l->warmup_tau >= 0) || !isfinite(l->warmup_tau))
        return bad(e, "[lamp]", "warmup_tau", l->warmup_tau, "must be >= 0");
    if (!(l->warm_band > 0) || !(l->warm_band < 1))
        return bad(e, "[lamp]", "warm_band", l->warm_band, "must be in (0, 1)");
    if (!(l->standby > 0) || !(l->standby < 1))
        return bad(e, "[lamp]", "standby", l->standby, "must be in (0, 1)");
    return 0;
}

static int check_reach(const gn_reach_cfg *r, gn_err *e)
{
    if (!(r->shadow_cone >= 0 && r->shadow_cone < 90))
        return bad(e, "[reach]", "shadow_cone", r->shadow_cone, "must be in [0, 90)");
    if (!(r->max_theta_o > 0 && r->max_theta_o <= 90))
        return bad(e, "[reach]", "max_theta_o", r->max_theta_o, "must be in (0, 90]");
    if (!(r->column_cone >= 0 && r->column_cone < 90))
        return bad(e, "[reach]", "column_cone", r->column_cone, "must be in [0, 90)");
    if (r->nzones < 0 || r->nzones > GN_MAX_ZONES)
        return gn_err_set(e, GN_ERANGE, "[reach]: %d zones (at most %d)", r->nzones, GN_MAX_ZONES);
    for (int k = 0; k < r->nzones; k++) {
        const gn_zone *z = &r->zones[k];
        if (!(z->az_lo >= 0 && z->az_lo <= z->az_hi && z->az_hi <= 360 && z->el_lo <= z->el_hi))
            return gn_err_set(e, GN_ERANGE,
                              "[zone.%s]: box az %g..%g el %g..%g is not 0 <= az_lo <= az_hi "
                              "<= 360, el_lo <= el_hi",
                              z->name, z->az_lo, z->az_hi, z->el_lo, z->el_hi);
        /* Collision checks step 0.25° along paths: thinner boxes could be jumped over. A
         * piece at the 0/360 wrap belongs to a wider zone and may be thin itself. */
        int wrap_piece = z->az_lo == 0 || z->az_hi == 360;
        if (z->el_hi - z->el_lo < 0.5 || (!wrap_piece && z->az_hi - z->az_lo < 0.5))
            return gn_err_set(e, GN_ERANGE,
                              "[zone.%s]: box az %g..%g el %g..%g is narrower than 0.5 deg",
                              z->name, z->az_lo, z->az_hi, z->el_lo, z->el_hi);
    }
    return 0;
}

int gn_instr_model_check(const gn_instr_model *m, gn_err *e)
{
    int rc;
    for (int k = 0; k < GN_NAXES; k++)
        if ((rc = check_axis(&m->axis[k], gn_axis_names[k], e)))
            return rc;
    if ((rc = check_lamp(&m->lamp, e)) || (rc = check_det(&m->det, e)) ||
        (rc = check_reach(&m->reach, e)))
        return rc;
    if (!(m->shutter_time >= 0) || !isfinite(m->shutter_time))
        return bad(e, "[sim]", "shutter_time", m->shutter_time, "must be >= 0");
    return 0;
}
