/* export_util.h — what the export tests share: a fit result as the fit stage leaves it,
 * made from the paper's parameters, and an emptied output directory. */
#ifndef GN_EXPORT_UTIL_H
#define GN_EXPORT_UTIL_H

#include "check.h"
#include "fit.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* A fit result as the fit stage leaves it, from the paper's parameters p. */
static inline gn_fit_result export_fit_of(const gn_walter_params *p)
{
    gn_fit_result r;
    memset(&r, 0, sizeof r);
    r.params = *p;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_walter_init(&r.model, p, &e) == 0, "%s", e.msg);
    r.variant = GN_FIT_PHYSICAL;
    for (int k = 0; k < GN_FP_N; k++)
        r.active[k] = 1;
    r.halfwidth_r_deg = 2 * 0.644 * p->alpha_r * 180 / M_PI;
    r.halfwidth_t_deg = 0.644 * p->alpha_t * 180 / M_PI;
    return r;
}

/* dir exists and holds no files (its files removed, or it created). */
static inline void fresh_dir(const char *dir)
{
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *de;
        char p[4400];
        while ((de = readdir(d)))
            if (de->d_name[0] != '.') {
                if (snprintf(p, sizeof p, "%s/%s", dir, de->d_name) < (int)sizeof p)
                    unlink(p);
            }
        closedir(d);
    }
    CHECK_MSG(mkdir(dir, 0777) == 0 || errno == EEXIST, "%s", dir);
}

#endif
