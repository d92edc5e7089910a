/* lamp.c — the source model both detector and monitor see: after switch-on the level
 * relaxes exponentially (tau) to the power setpoint, a setpoint change relaxes from the
 * level reached; output = level · (1 + drift_per_h · hours on), 0 when off or once the
 * bulb has failed; each reading draws its own multiplicative noise. */
#include "sim_int.h"

#include <math.h>
#include <string.h>

void gn_simi_lamp_init(gn_simi_lamp *l, const gn_sim_config *c)
{
    memset(l, 0, sizeof *l);
    l->cfg = c->lamp;
    l->m = c->model.lamp;
    l->sp = 1;
    /* A lamp fault certain to fire (prob 1) is a failure at a known time: exact for every
     * reading, whichever device asks. Lower probabilities fire on source operations. */
    l->t_fail = INFINITY;
    for (int k = 0; k < c->nfaults; k++)
        if (c->faults[k].kind == GN_FAULT_LAMP && c->faults[k].prob >= 1)
            l->t_fail = fmin(l->t_fail, c->faults[k].at);
}

double gn_simi_lamp_level(const gn_simi_lamp *l, double t)
{
    if (!l->on)
        return 0;
    if (l->m.warmup_tau <= 0)
        return l->sp; /* no warm-up: at the setpoint at once */
    if (t <= l->t_ref)
        return l->l_ref;
    return l->sp + (l->l_ref - l->sp) * exp(-(t - l->t_ref) / l->m.warmup_tau);
}

double gn_simi_lamp_output(const gn_simi_lamp *l, double t)
{
    if (!l->on || t >= l->t_fail)
        return 0;
    double hours = fmax(0, t - l->t_on) / 3600.0;
    return fmax(0, gn_simi_lamp_level(l, t) * (1 + l->cfg.drift_per_h * hours));
}

unsigned gn_simi_lamp_flags(const gn_simi_lamp *l, double t)
{
    unsigned f = 0;
    if (l->on)
        f |= GN_SOURCE_ON;
    if (t >= l->t_fail)
        return f | GN_SOURCE_FAULT;
    if (!l->on)
        return f;
    if (fabs(gn_simi_lamp_level(l, t) - l->sp) < l->m.warm_band * l->sp)
        f |= GN_SOURCE_WARM;
    if (l->sp <= l->m.standby * (1 + 1e-12))
        f |= GN_SOURCE_STANDBY;
    return f;
}

void gn_simi_lamp_set_on(gn_simi_lamp *l, int on, double now)
{
    if (on && !l->on) { /* cold start */
        l->on = 1;
        l->t_on = now;
        l->t_ref = now;
        l->l_ref = 0;
    } else if (!on) {
        l->on = 0;
    }
}

void gn_simi_lamp_set_power(gn_simi_lamp *l, double p, double now)
{
    if (l->on) {
        l->l_ref = gn_simi_lamp_level(l, now);
        l->t_ref = now;
    }
    l->sp = p;
}

double gn_simi_lamp_sample(gn_sim_world *w, double t)
{
    double out = gn_simi_lamp_output(&w->lamp, t);
    if (out > 0 && w->lamp.cfg.noise > 0)
        out *= 1 + w->lamp.cfg.noise * gn_simi_rng_gauss(&w->rng);
    return out;
}
