/* registry.c — the five sim drivers as one constant registry (pass the world as env to
 * gn_dev_open). Constant data only: every instance state lives in the world it is given. */
#include "sim_int.h"

static const gn_driver *const sim_drivers[] = {&gn_simi_drv_axis, &gn_simi_drv_source,
                                               &gn_simi_drv_shutter, &gn_simi_drv_detector,
                                               &gn_simi_drv_monitor};

static const gn_registry sim_registry = {sim_drivers, sizeof sim_drivers / sizeof sim_drivers[0]};

const gn_registry *gn_sim_registry(void)
{
    return &sim_registry;
}
