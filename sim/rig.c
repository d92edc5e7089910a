/* rig.c — a complete simulated instrument in one call: the world, the sample, and the
 * eight sim devices opened through the ordinary registry and gn_instr, exactly as goniod
 * opens real hardware from its config. */
#include "sim.h"

#include <string.h>

int gn_sim_rig_open(gn_sim_rig *rig, const gn_sim_config *cfg, gn_sim_sample *sample,
                    gn_clock *clk, gn_err *e)
{
    memset(rig, 0, sizeof *rig);
    int rc = gn_sim_world_new(&rig->world, cfg, clk, e);
    if (rc)
        return rc;
    if (sample)
        gn_sim_world_set_sample_vec(rig->world, gn_sim_sample_bsdf_vec, sample);
    gn_dev_config dc[GN_INSTR_NDEVICES];
    for (int k = 0; k < GN_INSTR_NDEVICES; k++)
        dc[k] = (gn_dev_config){.name = gn_instr_devices[k].name,
                                .driver = gn_instr_devices[k].sim_driver,
                                .where = "sim"};
    rc = gn_instr_open(&rig->instr, gn_sim_registry(), dc, GN_INSTR_NDEVICES, clk, rig->world, e);
    if (rc) {
        gn_sim_world_free(rig->world);
        rig->world = NULL;
    }
    return rc;
}

void gn_sim_rig_close(gn_sim_rig *rig)
{
    gn_instr_close(&rig->instr);
    gn_sim_world_free(rig->world);
    rig->world = NULL;
}
