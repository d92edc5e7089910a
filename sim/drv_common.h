/* drv_common.h — private to the sim drivers: what every sim device's open does first
 * (the world from env, one clock, strict options) and the option-override pattern. */
#ifndef GN_SIM_DRV_COMMON_H
#define GN_SIM_DRV_COMMON_H

#include "sim_int.h"

/* The world passed as env, checked against the clock the instrument opens with. */
static inline int gn_simi_open_world(const gn_dev_config *cfg, gn_clock *clk, void *env,
                                     const char *drv, gn_sim_world **w, gn_err *e)
{
    *w = env;
    if (!*w)
        return gn_err_set(e, GN_EINVAL, "%s needs the sim world as env (got NULL)", drv);
    if (clk && clk != (*w)->clk)
        return gn_err_set(e, GN_EINVAL, "device %s: its clock is not the sim world's clock",
                          cfg->name);
    return 0;
}

/* Read numeric option key into *field (keeping its value as the default). */
static inline int gn_simi_opt(const gn_dev_config *cfg, const char *key, double *field, gn_err *e)
{
    return gn_dev_opt_double(cfg, key, *field, field, e);
}

#endif
