/* config.c — the simulator's configuration: the instrument model's defaults
 * (instrument/model.c) plus the simulated noise and signal scale, and the consistency
 * check every config passes before a world uses it. */
#include "sim_int.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void gn_sim_config_default(gn_sim_config *c)
{
    memset(c, 0, sizeof *c);
    c->seed = 1;
    gn_instr_model_default(&c->model);
    c->lamp.drift_per_h = -0.002; /* the bulb dims by 0.2 % per hour of on-time */
    c->lamp.noise = 0.001;
    /* Noise floors 1e-4 of each range's full scale: 1e3 µA … 1e-6 µA rms is the > 1:10^7
     * dynamic range of the pab data sheet. Shot coefficient 2·q·B at B = 1 kHz in
     * µA²/µA: 2 · 1.602e-19 C · 1e3 Hz · 1e6 = 3.2e-10. */
    for (int g = 0; g < c->model.det.ngains; g++)
        c->det.noise_floor[g] = 1e-4 * c->model.det.full_scale[g];
    c->det.dark_offset = 2e-5;
    c->det.shot = 3.2e-10;
    c->det.scale = 1.0;
}

static int bad(gn_err *e, const char *what, const char *key, double v, const char *need)
{
    return gn_err_set(e, GN_ERANGE, "%s: %s = %g: %s", what, key, v, need);
}

static int check_det(const gn_sim_detector_cfg *d, int ngains, gn_err *e)
{
    for (int g = 0; g < ngains; g++)
        if (!(d->noise_floor[g] >= 0) || !isfinite(d->noise_floor[g]))
            return bad(e, "[detector]", "noise_floor", d->noise_floor[g], "must be >= 0");
    if (!isfinite(d->dark_offset))
        return bad(e, "[detector]", "dark_offset", d->dark_offset, "must be finite");
    if (!(d->shot >= 0) || !isfinite(d->shot))
        return bad(e, "[detector]", "shot", d->shot, "must be >= 0");
    if (!(d->scale > 0) || !isfinite(d->scale))
        return bad(e, "[detector]", "scale", d->scale, "must be > 0");
    return 0;
}

static int check_lamp(const gn_sim_lamp_cfg *l, gn_err *e)
{
    if (!isfinite(l->drift_per_h) || fabs(l->drift_per_h) >= 1)
        return bad(e, "[lamp]", "drift_per_h", l->drift_per_h, "must be in (-1, 1)");
    if (!(l->noise >= 0) || !(l->noise < 0.5))
        return bad(e, "[lamp]", "noise", l->noise, "must be in [0, 0.5)");
    return 0;
}

static int check_fault(const gn_sim_fault *f, int k, gn_err *e)
{
    if (f->kind <= GN_FAULT_NONE || f->kind > GN_FAULT_WEDGE)
        return gn_err_set(e, GN_ERANGE, "fault %d: unknown kind %d", k + 1, (int)f->kind);
    if (!f->device[0] && f->kind != GN_FAULT_LAMP)
        return gn_err_set(e, GN_EINVAL, "fault %d: no device named", k + 1);
    if (!isfinite(f->at))
        return gn_err_set(e, GN_ERANGE, "fault %d: at is not finite", k + 1);
    if (!(f->prob > 0 && f->prob <= 1))
        return gn_err_set(e, GN_ERANGE, "fault %d: prob = %g: must be in (0, 1]", k + 1, f->prob);
    return 0;
}

int gn_sim_config_check(const gn_sim_config *c, gn_err *e)
{
    int rc;
    if ((rc = gn_instr_model_check(&c->model, e)) || (rc = check_lamp(&c->lamp, e)) ||
        (rc = check_det(&c->det, c->model.det.ngains, e)))
        return rc;
    if (c->nfaults < 0 || c->nfaults > GN_SIM_MAX_FAULTS)
        return gn_err_set(e, GN_ERANGE, "%d faults (at most %d)", c->nfaults, GN_SIM_MAX_FAULTS);
    for (int k = 0; k < c->nfaults; k++)
        if ((rc = check_fault(&c->faults[k], k, e)))
            return rc;
    return 0;
}
