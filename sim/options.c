/* options.c — strict device options for the sim drivers: a key the driver does not know
 * is an error naming where it was configured, so typos never pass silently. */
#include "sim_int.h"

#include <stdio.h>
#include <string.h>

int gn_simi_opts_known(const gn_dev_config *cfg, const char *drv, const char *const *known,
                       gn_err *e)
{
    for (size_t k = 0; k < cfg->nopts; k++) {
        int ok = 0;
        for (const char *const *p = known; *p && !ok; p++)
            ok = strcmp(*p, cfg->opts[k].key) == 0;
        if (ok)
            continue;
        char list[256];
        size_t at = 0;
        list[0] = '\0';
        for (const char *const *p = known; *p && at < sizeof list; p++)
            at += (size_t)snprintf(list + at, sizeof list - at, "%s%s", p == known ? "" : ", ", *p);
        return gn_err_set(e, GN_EINVAL, "%s: unknown option '%s' for %s (known: %s)",
                          cfg->where ? cfg->where : cfg->name, cfg->opts[k].key, drv, list);
    }
    return 0;
}
