/* collide.c — the swept-path collision check: the joint path of all four axes (the new
 * motion for one of them, the others as they are already moving) is followed in time in
 * steps of at most 0.25° of any axis and each step handed to gn_path_check. A path that
 * enters the support column or a collision zone is refused with the zone's name; a path
 * that starts inside one may leave it. */
#include "sim_int.h"

#include <math.h>
#include <stdio.h>

static void joint_at(gn_sim_world *w, int role, const gn_simi_traj *tr, double t,
                     double ax[GN_NAXES])
{
    for (int k = 0; k < GN_NAXES; k++)
        ax[k] = gn_simi_traj_pos(k == role ? tr : &w->ax[k].tr, t);
}

static const char *zone_name(const gn_reach_cfg *r, const double h[GN_NAXES])
{
    double az = fmod(h[GN_AX_DET1], 360.0), el = h[GN_AX_DET2];
    if (az < 0)
        az += 360;
    for (int k = 0; k < r->nzones; k++) {
        const gn_zone *z = &r->zones[k];
        if (az >= z->az_lo && az <= z->az_hi && el >= z->el_lo && el <= z->el_hi)
            return z->name;
    }
    return "?";
}

int gn_simi_collide_check(gn_sim_world *w, int role, const gn_simi_traj *tr, const char *what,
                          gn_err *e)
{
    const gn_reach_cfg *r = &w->cfg.model.reach;
    double now = gn_clock_now(w->clk);
    double t_last = tr->t_end, vfast = 0;
    for (int k = 0; k < GN_NAXES; k++) {
        const gn_simi_traj *t = k == role ? tr : &w->ax[k].tr;
        if (t->n == 0 || t->t_end <= now)
            continue;
        t_last = fmax(t_last, t->t_end);
        vfast = fmax(vfast, w->ax[k].cfg.vmax);
    }
    if (t_last <= now || vfast <= 0)
        return 0;
    double a[GN_NAXES], b[GN_NAXES];
    joint_at(w, role, tr, now, a);
    double where;
    int here = gn_path_check(r, a, a, &where); /* exact obstacles at the start */
    if (here == GN_REACH_COLUMN || here == GN_REACH_ZONE)
        return 0; /* already inside (start position): moving out must stay possible */
    double step = 0.25 / vfast; /* zones are at least 0.5° wide (config check) */
    for (double t = now; t < t_last;) {
        double t2 = fmin(t + step, t_last), f;
        joint_at(w, role, tr, t2, b);
        int hit = gn_path_check(r, a, b, &f);
        if (hit == GN_REACH_COLUMN || hit == GN_REACH_ZONE) {
            double h[GN_NAXES];
            for (int k = 0; k < GN_NAXES; k++)
                h[k] = a[k] + f * (b[k] - a[k]);
            char obst[96];
            if (hit == GN_REACH_COLUMN)
                snprintf(obst, sizeof obst, "the sample-support column (%g deg cone)",
                         r->column_cone);
            else
                snprintf(obst, sizeof obst, "collision zone '%s'", zone_name(r, h));
            return gn_err_set(e, GN_ERANGE,
                              "%s refused: the path enters %s at det_axis1 = %.3f, "
                              "det_axis2 = %.3f (t = %.4f s)",
                              what, obst, h[GN_AX_DET1], h[GN_AX_DET2], t + f * (t2 - t));
        }
        for (int k = 0; k < GN_NAXES; k++)
            a[k] = b[k];
        t = t2;
    }
    return 0;
}
