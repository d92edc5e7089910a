/* drv_axis.c — the "sim-axis" driver: one motorised axis of the world (role from option
 * "role" or the device name). Moves need a homed, fault-free axis at rest and stay inside
 * the soft limits; hard limit switches stop a path; a stall fault ends a move halfway
 * with FAULT until the next homing run; "gone" makes the controller's watchdog stop the
 * axis. Options override the world config for this axis: vmax amax settle soft_lo
 * soft_hi hard_lo hard_hi home_time home_pos start_pos (first open only), timeout. */
#include "drv_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct sim_axis {
    gn_sim_world *w;
    int role;
    char name[GN_SIMI_NAME];
    double timeout;
} sim_axis;

static const char *const axis_opts[] = {"role",      "vmax",    "amax",    "settle",    "soft_lo",
                                        "soft_hi",   "hard_lo", "hard_hi", "home_time", "home_pos",
                                        "start_pos", "timeout", NULL};

static gn_simi_axis *phys(sim_axis *d)
{
    return &d->w->ax[d->role];
}

/* The link check of every op; a device found gone has its axis stopped by the watchdog. */
static int link(sim_axis *d, unsigned mask, gn_err *e)
{
    int gone;
    int rc = gn_simi_fault_link(d->w, d->name, mask, d->timeout, &gone, e);
    if (gone)
        gn_simi_axis_halt(d->w, d->role);
    return rc;
}

/* What keeps the axis from starting a new motion now, or 0. */
static int ready(sim_axis *d, double now, gn_err *e)
{
    gn_simi_axis *a = phys(d);
    gn_simi_axis_sync(a, now);
    if (a->fault)
        return gn_err_set(e, GN_ESTATE, "drive fault (stalled at %.4f deg): home the axis first",
                          a->tr.p_end);
    if (a->homing)
        return gn_err_set(e, GN_ESTATE, "homing in progress (done at t = %.6g s)", a->t_done);
    if (!a->homed)
        return gn_err_set(e, GN_ESTATE, "not homed: home the axis before moving it");
    if (now < a->tr.t_end)
        return gn_err_set(e, GN_ESTATE, "still moving (until t = %.6g s): stop or wait",
                          a->tr.t_end);
    return 0;
}

static int soft_ok(const gn_simi_axis *a, double p, const char *what, gn_err *e)
{
    if (p > a->cfg.soft_hi)
        return gn_err_set(e, GN_ERANGE, "%s %g is beyond the soft limit soft_hi = %g", what, p,
                          a->cfg.soft_hi);
    if (p < a->cfg.soft_lo)
        return gn_err_set(e, GN_ERANGE, "%s %g is beyond the soft limit soft_lo = %g", what, p,
                          a->cfg.soft_lo);
    return 0;
}

static int stall_fires(sim_axis *d)
{
    double now = gn_clock_now(d->w->clk);
    return gn_simi_fault_fire(d->w, d->name, GN_SIMI_F(GN_FAULT_STALL), now) == GN_FAULT_STALL;
}

static int ax_home(void *dev, gn_err *e)
{
    sim_axis *d = dev;
    int rc = link(d, GN_SIMI_F_LINK, e);
    if (rc)
        return rc;
    gn_simi_axis *a = phys(d);
    double now = gn_clock_now(d->w->clk);
    gn_simi_axis_sync(a, now);
    if (now < a->tr.t_end)
        return gn_err_set(e, GN_ESTATE, "still moving (until t = %.6g s): stop first", a->tr.t_end);
    gn_simi_traj tr = {0};
    if (gn_simi_traj_trapezoid(&tr, now, gn_simi_traj_pos(&a->tr, now), a->cfg.home_pos, a->vmax,
                               a->amax))
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    rc = gn_simi_axis_command(d->w, d->role, &tr, a->cfg.home_time + a->cfg.settle, 0, 1,
                              "homing", e);
    gn_simi_traj_free(&tr);
    if (rc)
        return rc;
    a->homing = 1;
    a->homed = 0;
    a->fault = 0;
    return 0;
}

static int ax_move(void *dev, double target, gn_err *e)
{
    sim_axis *d = dev;
    int rc = link(d, GN_SIMI_F_LINK, e);
    if (rc)
        return rc;
    if (!isfinite(target))
        return gn_err_set(e, GN_EINVAL, "target is not a finite number");
    gn_simi_axis *a = phys(d);
    double now = gn_clock_now(d->w->clk);
    if ((rc = ready(d, now, e)) || (rc = soft_ok(a, target, "target", e)))
        return rc;
    double p = gn_simi_traj_pos(&a->tr, now);
    if (p >= a->cfg.hard_hi && target > p)
        return gn_err_set(e, GN_ERANGE, "on the high limit switch (%g): only moves down", p);
    if (p <= a->cfg.hard_lo && target < p)
        return gn_err_set(e, GN_ERANGE, "on the low limit switch (%g): only moves up", p);
    gn_simi_traj tr = {0};
    if (gn_simi_traj_trapezoid(&tr, now, p, target, a->vmax, a->amax))
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    char what[64];
    snprintf(what, sizeof what, "move to %g", target);
    rc = gn_simi_axis_command(d->w, d->role, &tr, a->cfg.settle, stall_fires(d), 1, what, e);
    gn_simi_traj_free(&tr);
    if (!rc && gn_simi_fault_fire(d->w, d->name, GN_SIMI_F(GN_FAULT_WEDGE), now) == GN_FAULT_WEDGE)
        a->t_done = INFINITY; /* the controller never reports the move done: until a stop */
    return rc;
}

static int ax_set_limits(void *dev, double vmax, double amax, gn_err *e)
{
    sim_axis *d = dev;
    int rc = link(d, GN_SIMI_F_LINK, e);
    if (rc)
        return rc;
    gn_simi_axis *a = phys(d);
    if (!(vmax > 0 && vmax <= a->cfg.vmax))
        return gn_err_set(e, GN_ERANGE, "vmax %g outside (0, %g] deg/s", vmax, a->cfg.vmax);
    if (!(amax > 0 && amax <= a->cfg.amax))
        return gn_err_set(e, GN_ERANGE, "amax %g outside (0, %g] deg/s^2", amax, a->cfg.amax);
    a->vmax = vmax;
    a->amax = amax;
    return 0;
}

static int ax_status(void *dev, gn_axis_status *st, gn_err *e)
{
    sim_axis *d = dev;
    int rc = link(d, GN_SIMI_F_LINK, e);
    if (rc)
        return rc;
    gn_simi_axis *a = phys(d);
    double now = gn_clock_now(d->w->clk);
    gn_simi_axis_sync(a, now);
    st->position = gn_simi_traj_pos(&a->tr, now);
    st->velocity = gn_simi_traj_vel(&a->tr, now);
    st->done_at = a->t_done;
    unsigned f = 0;
    if (now < a->t_done)
        f |= GN_AXIS_MOVING;
    if (a->homed)
        f |= GN_AXIS_HOMED;
    if (a->fault)
        f |= GN_AXIS_FAULT;
    if (st->position <= a->cfg.hard_lo + 1e-9)
        f |= GN_AXIS_LIMIT_LOW;
    if (st->position >= a->cfg.hard_hi - 1e-9)
        f |= GN_AXIS_LIMIT_HIGH;
    st->flags = f;
    return 0;
}

/* Stop is the safe-state command: no injected timeout or garbage touches it. */
static int ax_stop(void *dev, gn_err *e)
{
    sim_axis *d = dev;
    int rc = link(d, GN_SIMI_F(GN_FAULT_GONE), e);
    if (rc)
        return rc;
    gn_simi_axis_halt(d->w, d->role);
    return 0;
}

static int ax_profile(void *dev, double t0, double dt, const double *pos, size_t n, gn_err *e)
{
    sim_axis *d = dev;
    int rc = link(d, GN_SIMI_F_LINK, e);
    if (rc)
        return rc;
    if (n < 2 || !pos)
        return gn_err_set(e, GN_EINVAL, "a profile needs at least 2 points (got %zu)", n);
    if (!(dt > 0) || !isfinite(dt) || !isfinite(t0))
        return gn_err_set(e, GN_EINVAL, "bad timing t0 = %g, dt = %g", t0, dt);
    gn_simi_axis *a = phys(d);
    double now = gn_clock_now(d->w->clk);
    if ((rc = ready(d, now, e)))
        return rc;
    if (t0 < now - 1e-3)
        return gn_err_set(e, GN_EINVAL, "profile starts at t0 = %.6g s, before now (%.6g s)", t0,
                          now);
    double p = gn_simi_traj_pos(&a->tr, now);
    if (!(fabs(pos[0] - p) <= 1e-6))
        return gn_err_set(e, GN_EINVAL, "profile starts at %.9g, not at the position %.9g", pos[0],
                          p);
    for (size_t k = 0; k < n; k++) {
        char what[48];
        snprintf(what, sizeof what, "profile point %zu", k);
        if (!isfinite(pos[k]))
            return gn_err_set(e, GN_EINVAL, "%s is not a finite number", what);
        if ((rc = soft_ok(a, pos[k], what, e)))
            return rc;
        double v = k + 1 < n ? fabs(pos[k + 1] - pos[k]) / dt : 0;
        if (v > a->vmax * (1 + 1e-9))
            return gn_err_set(e, GN_ERANGE,
                              "profile segment %zu..%zu needs %g deg/s, above vmax = %g deg/s", k,
                              k + 1, v, a->vmax);
    }
    gn_simi_traj tr = {0};
    if (gn_simi_traj_pvt(&tr, now, t0, dt, pos, n))
        return gn_err_set(e, GN_ENOMEM, "out of memory for %zu profile points", n);
    /* Head axes contour in pairs: the first of a pair waits unchecked for its partner,
     * the partner checks the joint path of both (and halts the first if it collides). */
    int head = d->role == GN_AX_DET1 || d->role == GN_AX_DET2;
    gn_simi_axis *partner = head ? &d->w->ax[d->role == GN_AX_DET1 ? GN_AX_DET2 : GN_AX_DET1] : NULL;
    int second = head && partner->c_pending && partner->c_t0 == t0 && partner->c_dt == dt &&
                 partner->c_n == n;
    rc = gn_simi_axis_command(d->w, d->role, &tr, 0, stall_fires(d), !head || second, "profile",
                              e);
    gn_simi_traj_free(&tr);
    if (rc && second) {
        /* The contour is refused as a whole: a partner that has not started yet stays
         * where it is, one already under way decelerates. */
        int prole = d->role == GN_AX_DET1 ? GN_AX_DET2 : GN_AX_DET1;
        if (now <= partner->c_t0) {
            gn_simi_traj rest = {0};
            gn_simi_traj_rest(&rest, now, gn_simi_traj_pos(&partner->tr, now));
            gn_simi_world_changing(d->w);
            gn_simi_traj old = partner->tr;
            partner->tr = rest;
            partner->t_done = now;
            gn_simi_traj_free(&old);
        } else {
            gn_simi_axis_halt(d->w, prole);
        }
        partner->c_pending = 0;
    } else if (!rc && head && !second) {
        a->c_pending = 1, a->c_t0 = t0, a->c_dt = dt, a->c_n = n;
    } else if (!rc && second) {
        partner->c_pending = 0;
    }
    return rc;
}

static void ax_close(void *dev)
{
    sim_axis *d = dev;
    if (!d)
        return;
    phys(d)->dev[0] = '\0';
    free(d);
}

static int role_of(const gn_dev_config *cfg, int *role, gn_err *e)
{
    const char *r = gn_dev_opt_get(cfg, "role");
    if (!r)
        r = cfg->name;
    for (int k = 0; k < GN_NAXES; k++)
        if (strcmp(r, gn_axis_names[k]) == 0) {
            *role = k;
            return 0;
        }
    return gn_err_set(e, GN_EINVAL,
                      "%s: role '%s' is not an axis (sample_theta, sample_phi, det_axis1, "
                      "det_axis2); set option role",
                      cfg->where ? cfg->where : cfg->name, r);
}

static int ax_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    gn_sim_world *w;
    int role = 0, rc;
    if ((rc = gn_simi_open_world(cfg, clk, env, "sim-axis", &w, e)) ||
        (rc = gn_simi_opts_known(cfg, "sim-axis", axis_opts, e)) || (rc = role_of(cfg, &role, e)))
        return rc;
    gn_simi_axis *a = &w->ax[role];
    if (a->dev[0])
        return gn_err_set(e, GN_ESTATE, "axis %s is already open as device '%s'",
                          gn_axis_names[role], a->dev);
    gn_sim_config *tmp = malloc(sizeof *tmp);
    if (!tmp)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    *tmp = w->cfg;
    gn_axis_model *c = &tmp->model.axis[role];
    *c = a->cfg;
    double timeout = 1.0;
    if ((rc = gn_simi_opt(cfg, "vmax", &c->vmax, e)) ||
        (rc = gn_simi_opt(cfg, "amax", &c->amax, e)) ||
        (rc = gn_simi_opt(cfg, "settle", &c->settle, e)) ||
        (rc = gn_simi_opt(cfg, "soft_lo", &c->soft_lo, e)) ||
        (rc = gn_simi_opt(cfg, "soft_hi", &c->soft_hi, e)) ||
        (rc = gn_simi_opt(cfg, "hard_lo", &c->hard_lo, e)) ||
        (rc = gn_simi_opt(cfg, "hard_hi", &c->hard_hi, e)) ||
        (rc = gn_simi_opt(cfg, "home_time", &c->home_time, e)) ||
        (rc = gn_simi_opt(cfg, "home_pos", &c->home_pos, e)) ||
        (rc = gn_simi_opt(cfg, "start_pos", &c->start_pos, e)) ||
        (rc = gn_simi_opt(cfg, "timeout", &timeout, e))) {
        free(tmp);
        return rc;
    }
    gn_err in;
    gn_err_clear(&in);
    rc = gn_sim_config_check(tmp, &in);
    gn_axis_model nc = *c;
    free(tmp);
    if (rc)
        return gn_err_set(e, rc, "%s: %s", cfg->where ? cfg->where : cfg->name, in.msg);
    if (!(timeout >= 0))
        return gn_err_set(e, GN_ERANGE, "option timeout = %g: must be >= 0", timeout);
    sim_axis *d = calloc(1, sizeof *d);
    if (!d)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    d->w = w;
    d->role = role;
    d->timeout = timeout;
    snprintf(d->name, sizeof d->name, "%s", cfg->name);
    if (!a->opened_once && gn_dev_opt_get(cfg, "start_pos"))
        gn_simi_traj_rest(&a->tr, gn_clock_now(w->clk), nc.start_pos);
    a->cfg = nc;
    a->vmax = nc.vmax;
    a->amax = nc.amax;
    a->opened_once = 1;
    snprintf(a->dev, sizeof a->dev, "%s", cfg->name);
    *dev = d;
    return 0;
}

static const gn_axis_ops axis_ops = {
    .api_version = GN_DRV_API_VERSION,
    .home = ax_home,
    .move_abs = ax_move,
    .set_limits = ax_set_limits,
    .status = ax_status,
    .stop = ax_stop,
    .move_profile = ax_profile,
    .close = ax_close,
};

const gn_driver gn_simi_drv_axis = {
    .name = "sim-axis",
    .cls = GN_DEV_AXIS,
    .api_version = GN_DRV_API_VERSION,
    .open = ax_open,
    .ops = &axis_ops,
};
