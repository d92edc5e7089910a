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
    gn_dev_config dc[8] = {
        {.name = gn_axis_names[0], .driver = "sim-axis", .where = "sim"},
        {.name = gn_axis_names[1], .driver = "sim-axis", .where = "sim"},
        {.name = gn_axis_names[2], .driver = "sim-axis", .where = "sim"},
        {.name = gn_axis_names[3], .driver = "sim-axis", .where = "sim"},
        {.name = GN_INSTR_SOURCE, .driver = "sim-source", .where = "sim"},
        {.name = GN_INSTR_SHUTTER, .driver = "sim-shutter", .where = "sim"},
        {.name = GN_INSTR_DETECTOR, .driver = "sim-detector", .where = "sim"},
        {.name = GN_INSTR_MONITOR, .driver = "sim-monitor", .where = "sim"},
    };
    rc = gn_instr_open(&rig->instr, gn_sim_registry(), dc, 8, clk, rig->world, e);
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
