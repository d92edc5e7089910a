/* motion.c — an axis's physical state in the world and how a new motion is installed:
 * hard limit switches end a path where it would leave [hard_lo, hard_hi], a stall ends it
 * halfway with a drive fault, the joint path of all axes must stay clear of the column and
 * the collision zones, and streaming detectors catch up before anything changes. */
#include "sim_int.h"

#include <math.h>
#include <string.h>

void gn_simi_axis_init(gn_simi_axis *a, const gn_axis_model *cfg, double now)
{
    memset(a, 0, sizeof *a);
    a->cfg = *cfg;
    a->vmax = cfg->vmax;
    a->amax = cfg->amax;
    gn_simi_traj_rest(&a->tr, now, cfg->start_pos);
    a->t_done = now;
}

void gn_simi_axis_sync(gn_simi_axis *a, double now)
{
    if (a->stall_pending && now >= a->tr.t_end) {
        a->stall_pending = 0;
        a->fault = 1;
        a->homed = 0; /* a stalled stepper has lost its position reference */
    }
    if (a->homing && now >= a->t_done) {
        a->homing = 0;
        a->homed = 1;
    }
}

/* When the path starts moving (after a PVT's wait for t0). */
static double move_start(const gn_simi_traj *tr)
{
    if (tr->n == 0)
        return tr->t_end;
    if (tr->n > 1 && tr->s[0].v == 0 && tr->s[0].a == 0)
        return tr->s[1].t;
    return tr->s[0].t;
}

static void install(gn_sim_world *w, int role, gn_simi_traj *tr, double t_done, int stall)
{
    gn_simi_axis *a = &w->ax[role];
    gn_simi_world_changing(w); /* readings owed so far use the old path */
    gn_simi_traj old = a->tr;
    a->tr = *tr;
    *tr = old;
    a->t_done = t_done;
    a->stall_pending = stall;
    a->homing = 0;
}

int gn_simi_axis_command(gn_sim_world *w, int role, gn_simi_traj *tr, double settle, int stall,
                         int check, const char *what, gn_err *e)
{
    gn_simi_axis *a = &w->ax[role];
    double now = gn_clock_now(w->clk), th, ph;
    if (gn_simi_traj_cross(tr, now, a->cfg.hard_lo, a->cfg.hard_hi, &th, &ph)) {
        gn_simi_traj_cut(tr, th, ph); /* the limit switch stops the drive there */
        settle = 0;
    }
    if (stall) {
        double t0 = move_start(tr);
        if (tr->t_end > t0) {
            double tm = 0.5 * (t0 + tr->t_end);
            gn_simi_traj_cut(tr, tm, gn_simi_traj_pos(tr, tm));
        }
        settle = 0;
    }
    int rc = check ? gn_simi_collide_check(w, role, tr, what, e) : 0;
    if (rc)
        return rc;
    install(w, role, tr, tr->t_end + settle, stall);
    w->ax[role].c_pending = 0;
    return 0;
}

void gn_simi_axis_halt(gn_sim_world *w, int role)
{
    gn_simi_axis *a = &w->ax[role];
    double now = gn_clock_now(w->clk);
    gn_simi_axis_sync(a, now);
    double p = gn_simi_traj_pos(&a->tr, now), v = gn_simi_traj_vel(&a->tr, now);
    gn_simi_traj tr = {0};
    if (gn_simi_traj_decel(&tr, now, p, v, a->amax))
        gn_simi_traj_rest(&tr, now, p); /* no memory: stop dead rather than not at all */
    double th, ph;
    if (gn_simi_traj_cross(&tr, now, a->cfg.hard_lo, a->cfg.hard_hi, &th, &ph))
        gn_simi_traj_cut(&tr, th, ph);
    install(w, role, &tr, tr.t_end, 0);
    gn_simi_traj_free(&tr);
}
