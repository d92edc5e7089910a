/* world.c — the simulated instrument's shared state: a copy of the config, the clock it
 * runs on, the seeded random generator, the four axes, lamp, shutter, sample and fault
 * bookkeeping; and the hook that lets streaming detectors catch up before any of that
 * state changes, so every reading is computed with the state at its own time. */
#include "sim_int.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int gn_sim_world_new(gn_sim_world **out, const gn_sim_config *cfg, gn_clock *clk, gn_err *e)
{
    *out = NULL;
    if (!clk)
        return gn_err_set(e, GN_EINVAL, "sim world: no clock");
    gn_err in;
    gn_err_clear(&in);
    int rc = gn_sim_config_check(cfg, &in);
    if (rc)
        return gn_err_set(e, rc, "sim config: %s", in.msg);
    gn_sim_world *w = calloc(1, sizeof *w);
    if (!w)
        return gn_err_set(e, GN_ENOMEM, "sim world: out of memory");
    w->cfg = *cfg;
    w->clk = clk;
    gn_simi_rng_seed(&w->rng, cfg->seed);
    double now = gn_clock_now(clk);
    for (int k = 0; k < GN_NAXES; k++)
        gn_simi_axis_init(&w->ax[k], &cfg->model.axis[k], now);
    gn_simi_lamp_init(&w->lamp, cfg);
    w->sh.time = cfg->model.shutter_time;
    w->sh.t_change = now;
    w->bsdf = gn_sim_bsdf_lambert;
    *out = w;
    return 0;
}

void gn_sim_world_free(gn_sim_world *w)
{
    if (!w)
        return;
    for (int k = 0; k < GN_NAXES; k++)
        gn_simi_traj_free(&w->ax[k].tr);
    free(w);
}

void gn_sim_world_set_sample(gn_sim_world *w, gn_sim_bsdf_fn fn, void *ctx)
{
    gn_simi_world_changing(w);
    w->bsdf = fn ? fn : gn_sim_bsdf_lambert;
    w->bsdf_ctx = fn ? ctx : NULL;
    w->bsdf_vec = NULL;
}

void gn_sim_world_set_sample_vec(gn_sim_world *w, gn_sim_bsdf_vec_fn fn, void *ctx)
{
    gn_simi_world_changing(w);
    w->bsdf_vec = fn;
    w->bsdf_ctx = ctx;
}

gn_clock *gn_sim_world_clock(gn_sim_world *w)
{
    return w->clk;
}

const gn_sim_config *gn_sim_world_config(const gn_sim_world *w)
{
    return &w->cfg;
}

void gn_simi_world_changing(gn_sim_world *w)
{
    for (int k = 0; k < GN_SIMI_MAX_DETS; k++)
        if (w->dets[k].det)
            w->dets[k].catch_up(w->dets[k].det);
}

int gn_simi_world_add_det(gn_sim_world *w, void *det, void (*catch_up)(void *), gn_err *e)
{
    for (int k = 0; k < GN_SIMI_MAX_DETS; k++)
        if (!w->dets[k].det) {
            w->dets[k] = (gn_simi_det_hook){det, catch_up};
            return 0;
        }
    return gn_err_set(e, GN_ERANGE, "the sim world has room for %d detectors", GN_SIMI_MAX_DETS);
}

void gn_simi_world_del_det(gn_sim_world *w, void *det)
{
    for (int k = 0; k < GN_SIMI_MAX_DETS; k++)
        if (w->dets[k].det == det)
            w->dets[k] = (gn_simi_det_hook){NULL, NULL};
}

int gn_simi_claim(char slot[GN_SIMI_NAME], const char *what, const char *dev, gn_err *e)
{
    if (slot[0])
        return gn_err_set(e, GN_ESTATE, "the sim world's %s is already open as device '%s'", what,
                          slot);
    snprintf(slot, GN_SIMI_NAME, "%s", dev);
    return 0;
}

double gn_sim_bsdf_lambert(void *ctx, const gn_angles *a)
{
    double albedo = ctx ? *(const double *)ctx : 0.5;
    int lit_front = a->theta_i < 90, seen_front = a->theta_o < 90;
    return lit_front == seen_front ? albedo / M_PI : 0;
}
