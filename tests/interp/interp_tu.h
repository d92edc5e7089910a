/* interp_tu.h — what the interp tests share: scoring an interpolant against a data set's
 * truth.txt (held-out "θi φi θo φo bsdf" from the long-double reference) per part, against
 * the reference model at arbitrary incident directions (tests/bsdf/bsdf_ref.h, independent
 * of bsdf/ and interp/), and a small synthetic data set on a hand-made incident list.
 * Header-only, test code only. */
#ifndef GN_TEST_INTERP_TU_H
#define GN_TEST_INTERP_TU_H

#include "../bsdf/bsdf_ref.h"
#include "../fit/fitdata.h"
#include "interp.h"

typedef struct tu_err {
    double se, sy, sl;
    size_t n;
} tu_err;

static inline void tu_add(tu_err *a, double f, double y)
{
    a->se += (f - y) * (f - y);
    a->sy += y * y;
    double l = log(fmax(f, 0) + 1e-3) - log(fmax(y, 0) + 1e-3);
    a->sl += l * l;
    a->n++;
}

static inline double tu_rel(const tu_err *a)
{
    return a->sy > 0 ? sqrt(a->se / a->sy) : INFINITY;
}

static inline double tu_log(const tu_err *a)
{
    return a->n ? sqrt(a->sl / (double)a->n) : INFINITY;
}

/* The interpolant of d built on 2 threads (statistics into st, which may be NULL), the
 * build CHECKed; NULL when it failed. */
static inline gn_interp *tu_build(const gn_fit_data *d, gn_interp_stats *st)
{
    gn_err e;
    gn_err_clear(&e);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    gn_interp *ip = NULL;
    CHECK_MSG(gn_interp_build(d, &o, &ip, st, &e) == 0, "%s", e.msg);
    return ip;
}

/* The generated set <set> (tests/data/gen_mountain) loaded into d with its 8-nearest
 * solid-angle weights, its exact model from params.json into *p and *m, and the
 * interpolant built on 2 threads; each step CHECKed. NULL when the build failed (d still
 * to be freed by the caller). */
static inline gn_interp *tu_build_set(const char *set, gn_fit_data *d, gn_walter_params *p,
                                      gn_walter *m)
{
    gn_fit_data_init(d);
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(fd_load_set(d, set, &e) == 0, "%s", e.msg);
    CHECK(gn_fit_data_weights(d, 8, &e) == 0);
    CHECK(fd_truth(set, p) == 0);
    CHECK(gn_walter_init(m, p, &e) == 0);
    return tu_build(d, NULL);
}

/* Score ip on data/mountain/<set>/truth.txt: R (same side) and T. Returns the line count. */
static inline size_t tu_truth(const gn_interp *ip, const char *set, tu_err *r, tu_err *t)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/mountain/%s/truth.txt", check_data_dir(), set);
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    char line[512];
    size_t n = 0;
    while (fgets(line, sizeof line, f)) {
        double ti, pi, to, po, y;
        if (line[0] == '#' || sscanf(line, "%lf %lf %lf %lf %lf", &ti, &pi, &to, &po, &y) != 5)
            continue;
        double i[3], o[3];
        gn_dir_from_pab(ti, pi, i);
        gn_dir_from_pab(to, po, o);
        double fh = gn_interp_eval(ip, i, o);
        tu_add(i[2] * o[2] > 0 ? r : t, fh, y);
        n++;
    }
    fclose(f);
    return n;
}

static inline uint64_t tu_next(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return *s >> 11;
}

static inline double tu_u01(uint64_t *s)
{
    return (double)tu_next(s) * 0x1.0p-53;
}

/* Score ip against the reference model p at incidence (θi, φi): n directions uniform in
 * solid angle up to θo 85° on each measured side. */
static inline void tu_model(const gn_interp *ip, const gn_walter_params *p, double ti, double pi,
                            int n, int sides, uint64_t *s, tu_err *r, tu_err *t)
{
    double i[3];
    gn_dir_from_pab(ti, pi, i);
    double zmin = cos(85 * M_PI / 180);
    for (int k = 0; k < n; k++)
        for (int side = 0; side < sides; side++) {
            double z = zmin + (1 - zmin) * tu_u01(s), ph = 2 * M_PI * tu_u01(s);
            double o[3] = {sqrt(1 - z * z) * cos(ph), sqrt(1 - z * z) * sin(ph), side ? -z : z};
            tu_add(side ? t : r, gn_interp_eval(ip, i, o), (double)ref_f(p, i, o));
        }
}

/* A noise-free synthetic set from the reference-checked model m on the given incidences
 * (n_dir Fibonacci directions per hemisphere, a zoom scan of n_zoom around the peaks),
 * weights set. */
static inline int tu_synth(gn_fit_data *d, const gn_walter *m, const double *th, const double *ph,
                           int n, int n_dir, int n_zoom, gn_err *e)
{
    gn_fit_synth_spec sp = {th, ph, n, n_dir, n_zoom, 15, 0, 88, 0, 0, 0, 7};
    int rc = gn_fit_synth(d, m, &sp, e);
    return rc ? rc : gn_fit_data_weights(d, 8, e);
}

#endif
