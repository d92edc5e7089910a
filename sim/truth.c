/* truth.c — the simulator's ground truth for tests and checks: exact axis positions and
 * velocities, lamp output, shutter transmission and noise-free signal at a time, and
 * whether the instrument is in its safe state. */
#include "sim_int.h"

#include <math.h>
#include <stdio.h>

double gn_sim_axis_position(gn_sim_world *w, int role, double t)
{
    if (role < 0 || role >= GN_NAXES)
        return NAN;
    return gn_simi_traj_pos(&w->ax[role].tr, t);
}

double gn_sim_axis_velocity(gn_sim_world *w, int role, double t)
{
    if (role < 0 || role >= GN_NAXES)
        return NAN;
    return gn_simi_traj_vel(&w->ax[role].tr, t);
}

void gn_sim_axes_at(gn_sim_world *w, double t, double ax[GN_NAXES])
{
    for (int k = 0; k < GN_NAXES; k++)
        ax[k] = gn_simi_traj_pos(&w->ax[k].tr, t);
}

double gn_sim_lamp_output(gn_sim_world *w, double t)
{
    return gn_simi_lamp_output(&w->lamp, t);
}

double gn_sim_shutter_transmission(gn_sim_world *w, double t)
{
    return gn_simi_shutter_tr(&w->sh, t);
}

double gn_sim_signal_at(gn_sim_world *w, double t)
{
    return gn_simi_signal(w, t, gn_simi_lamp_output(&w->lamp, t));
}

int gn_sim_world_safe(gn_sim_world *w, char *why, size_t n)
{
    double now = gn_clock_now(w->clk);
    char dummy[8];
    if (!why) {
        why = dummy;
        n = sizeof dummy;
    }
    for (int k = 0; k < GN_NAXES; k++)
        if (now < w->ax[k].tr.t_end) {
            snprintf(why, n, "axis %s is moving (%.3g deg/s, stops at t=%.6g)", gn_axis_names[k],
                     gn_simi_traj_vel(&w->ax[k].tr, now), w->ax[k].tr.t_end);
            return 0;
        }
    if (w->sh.target || gn_simi_shutter_tr(&w->sh, now) > 0) {
        snprintf(why, n, "shutter not closed (transmission %.3g)", gn_simi_shutter_tr(&w->sh, now));
        return 0;
    }
    unsigned lf = gn_simi_lamp_flags(&w->lamp, now);
    if ((lf & GN_SOURCE_ON) && !(lf & (GN_SOURCE_STANDBY | GN_SOURCE_FAULT))) {
        snprintf(why, n, "lamp on at power %.3g (standby is %.3g)", w->lamp.sp,
                 w->lamp.m.standby);
        return 0;
    }
    snprintf(why, n, "safe");
    return 1;
}
