/* wire.c — the hub under the wire-level simulators: a simulated rig whose eight sim
 * devices the protocol servers call, one call at a time, under one mutex (the world is
 * not thread-safe; each server runs its own thread). */
#include "sim.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

struct gn_wire {
    gn_sim_rig rig;
    gn_clock *clk;
    pthread_mutex_t mu;
};

int gn_wire_new(gn_wire **out, const gn_sim_config *cfg, gn_sim_sample *sample, gn_clock *clk,
                gn_err *e)
{
    *out = NULL;
    gn_wire *w = calloc(1, sizeof *w);
    if (!w)
        return gn_err_set(e, GN_ENOMEM, "wire simulator: out of memory");
    int rc = gn_sim_rig_open(&w->rig, cfg, sample, clk, e);
    if (rc) {
        free(w);
        return rc;
    }
    w->clk = clk;
    pthread_mutex_init(&w->mu, NULL);
    *out = w;
    return 0;
}

void gn_wire_free(gn_wire *w)
{
    if (!w)
        return;
    gn_sim_rig_close(&w->rig);
    pthread_mutex_destroy(&w->mu);
    free(w);
}

gn_sim_world *gn_wire_world(gn_wire *w)
{
    return w->rig.world;
}

gn_clock *gn_wire_clock(gn_wire *w)
{
    return w->clk;
}

gn_dev *gn_wire_device(gn_wire *w, const char *name)
{
    gn_instr *in = &w->rig.instr;
    for (int k = 0; k < GN_NAXES; k++)
        if (strcmp(in->axis[k].name, name) == 0)
            return &in->axis[k];
    gn_dev *d[4] = {&in->source, &in->shutter, &in->detector, &in->monitor};
    for (int k = 0; k < 4; k++)
        if (d[k]->drv && strcmp(d[k]->name, name) == 0)
            return d[k];
    return NULL;
}

void gn_wire_lock(gn_wire *w)
{
    pthread_mutex_lock(&w->mu);
}

void gn_wire_unlock(gn_wire *w)
{
    pthread_mutex_unlock(&w->mu);
}
