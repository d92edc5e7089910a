/* fitdata.h — helpers the fit tests share: load one of the Mountain test data sets
 * (every r_*.txt / t_*.txt of a folder) with weights and a held-out fraction, read the
 * folder's params.json truth, print a fit in one line, and build synthetic data sets
 * from the walter-iso truth. Header-only (static functions), test code only. */
#ifndef GN_TEST_FITDATA_H
#define GN_TEST_FITDATA_H

#include "check.h"
#include "fit.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static inline int fd_cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Load every r_*.txt and t_*.txt of data/mountain/<name> (every `stride`-th file only when
 * stride > 1 is not used: all files). Returns 0 or a GN_E* code. */
static inline int fd_load_set(gn_fit_data *d, const char *name, gn_err *e)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/mountain/%s", check_data_dir(), name);
    DIR *dp = opendir(dir);
    if (!dp)
        return gn_err_set(e, GN_EIO, "%s: cannot open", dir);
    char *names[256];
    int n = 0;
    struct dirent *de;
    while ((de = readdir(dp)) && n < 256) {
        size_t l = strlen(de->d_name);
        if ((de->d_name[0] == 'r' || de->d_name[0] == 't') && de->d_name[1] == '_' && l > 4 &&
            strcmp(de->d_name + l - 4, ".txt") == 0)
            names[n++] = strdup(de->d_name);
    }
    closedir(dp);
    qsort(names, (size_t)n, sizeof *names, fd_cmp_str);
    int rc = 0;
    for (int k = 0; k < n; k++) {
        char path[8192];
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        if (!rc)
            rc = gn_fit_data_load_pab(d, path, e);
        free(names[k]);
    }
    return rc;
}

/* "key": number in a flat JSON text, or def. */
static inline double fd_json_num(const char *js, const char *key, double def)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\"", key);
    const char *p = strstr(js, pat);
    if (!p)
        return def;
    p = strchr(p + strlen(pat), ':');
    return p ? strtod(p + 1, NULL) : def;
}

/* The truth of a data set (params.json). */
static inline int fd_truth(const char *name, gn_walter_params *p)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/mountain/%s/params.json", check_data_dir(), name);
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    static char js[65536];
    size_t n = fread(js, 1, sizeof js - 1, f);
    fclose(f);
    js[n] = 0;
    memset(p, 0, sizeof *p);
    p->model = strstr(js, "\"thin\"") ? GN_MODEL_THIN : strstr(js, "\"aniso\"") ? GN_MODEL_ANISO
                                                                                 : GN_MODEL_WALTER;
    p->kd = fd_json_num(js, "kd", 0);
    p->ksr = fd_json_num(js, "ksr", 0);
    p->f0r = fd_json_num(js, "f0r", 0);
    p->alpha_r = fd_json_num(js, "alpha_r", 0);
    p->alpha_rx = fd_json_num(js, "alpha_rx", p->alpha_r);
    p->alpha_ry = fd_json_num(js, "alpha_ry", p->alpha_r);
    p->kst = fd_json_num(js, "kst", 0);
    p->f0t = fd_json_num(js, "f0t", 0);
    p->alpha_t = fd_json_num(js, "alpha_t", 0);
    p->eta_i = 1.0;
    p->eta_o = fd_json_num(js, "eta", 1.5);
    p->kdt = fd_json_num(js, "kdt", 0);
    return 0;
}

static inline void fd_print(const char *tag, const gn_fit_result *r)
{
    const gn_walter_params *p = &r->params;
    fprintf(stderr,
            "%s: %s kd %.5g ksr %.5g f0r %.4g ar %.6g | t %.5g at %.6g eta %.6g kdt %.3g | "
            "held rel %.4g log %.4g | flags 0x%x rcond %.2g corr %.3g aniso %.3g rho %.3g | %.2f s (grid %.2f "
            "starts %.2f refine %.2f/%d polish %.2f/%d) n %zu/%zu\n",
            tag, gn_fit_variant_name(r->variant), p->kd, p->ksr, p->f0r, p->alpha_r,
            r->p[GN_FP_T], p->alpha_t, p->eta_o, p->kdt, r->held.rel_rms, r->held.log_rms,
            r->flags, r->rcond, r->corr_alphat_eta, r->anisotropy, r->residual_corr, r->seconds, r->seconds_grid,
            r->seconds_starts, r->seconds_refine, r->iter_refine, r->seconds_polish, r->iter_polish,
            r->n_fit_stage, r->n_train);
    for (int k = 0; k < r->nnotes; k++)
        fprintf(stderr, "  note: %s\n", r->notes[k]);
}

/* Relative difference. */
static inline double fd_rel(double a, double b)
{
    return fabs(a - b) / fabs(b);
}

#endif
