/* cmd_sim_plan.c — `gonio sim --plan PLAN`: run a measurement plan's compiled program on
 * the simulator through the same step executor goniod uses, and write one Mountain file
 * per scan (incident direction × hemisphere). With the same instrument config and seed,
 * the files hold exactly the samples goniod stores for that plan. */
#include "cli.h"
#include "daemon.h"
#include "sim.h"
#include "pabopto.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

typedef struct plan_sink {
    gn_pab_writer **w; /* per scan */
    long long *count;
    double dark, scale;
    int raw;
} plan_sink;

static int on_primary(void *ctx, int scan, const gn_reading *r, size_t n, gn_err *e)
{
    plan_sink *ps = ctx;
    for (size_t k = 0; k < n; k++) {
        gn_angles a;
        gn_geom_to_sample(r[k].ax, &a);
        double v = r[k].value;
        if (!ps->raw) {
            double mon = isfinite(r[k].monitor) && r[k].monitor > 0 ? r[k].monitor : 1.0;
            v = (v - ps->dark) / (ps->scale * mon * fabs(cos(a.theta_o * M_PI / 180)));
        }
        gn_pab_sample s = {a.theta_o, a.phi_o, {v, 0, 0}, 0};
        int rc = gn_pab_writer_put(ps->w[scan], &s, e);
        if (rc)
            return rc;
        ps->count[scan]++;
    }
    return 0;
}

/* The latest dark (mean of the step's reads) normalises what follows. */
typedef struct dark_acc {
    plan_sink *ps;
    double sum;
    long n;
} dark_acc;

static int on_dark(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    (void)e;
    dark_acc *d = ctx;
    for (size_t k = 0; k < n; k++)
        d->sum += r[k].value, d->n++;
    return 0;
}

int cmd_sim_plan(const char *plan_path, const char *config, const char *seed_s, const char *out,
                 int raw, int json)
{
    gn_err e;
    gn_err_clear(&e);
    gn_plan p;
    gn_program g;
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    gn_sim_sample *sample = gn_sim_sample_new();
    int rc = gn_plan_load(&p, plan_path, &e);
    if (rc) {
        gn_sim_sample_free(sample);
        return cli_fail("sim", &e);
    }
    if ((config && (rc = gn_sim_config_load(&cfg, config, gn_sim_sample_kv, sample, &e))) ||
        (rc = gn_sim_sample_ready(sample, &e)) || (rc = gn_plan_compile(&p, &cfg.model, &g, &e))) {
        gn_plan_free(&p);
        gn_sim_sample_free(sample);
        return cli_fail("sim", &e);
    }
    if (seed_s)
        cfg.seed = strtoull(seed_s, NULL, 10);
    for (size_t k = 0; k < g.nproblem && !rc; k++)
        if (g.problem[k].fatal)
            rc = gn_err_set(&e, GN_EINVAL, "%s: %s: %s", plan_path, g.problem[k].path,
                            g.problem[k].what);
    plan_sink ps = {calloc(g.nscan + 1, sizeof *ps.w), calloc(g.nscan + 1, sizeof *ps.count), 0,
                    cfg.det.scale, raw};
    if (!rc && mkdir(out, 0777) != 0 && errno != EEXIST)
        rc = gn_err_set(&e, GN_EIO, "%s: cannot create directory: %s", out, strerror(errno));
    for (size_t k = 0; k < g.nscan && !rc; k++) {
        const gn_prog_scan *sc = &g.scan[k];
        double ti = p.incident[sc->incident][0], pi = p.incident[sc->incident][1];
        char path[4096], tn[40], pn[40], ang[90];
        cli_angle_name(tn, sizeof tn, ti, 2);
        cli_angle_name(pn, sizeof pn, pi, 3);
        snprintf(path, sizeof path, "%s/%c_%s_%s.txt", out, sc->hemisphere, tn, pn);
        gn_fmt_double(tn, sizeof tn, ti);
        gn_fmt_double(pn, sizeof pn, pi);
        snprintf(ang, sizeof ang, "%s\t%s", tn, pn);
        char name[160];
        snprintf(name, sizeof name, "\"%s\"", p.sample_name);
        gn_pab_key keys[] = {
            {"pgII", raw ? "[uA] data, simulated by gonio sim --plan"
                         : "[BSDF] data, simulated by gonio sim --plan"},
            {"sample_name", name},
            {"incident_angle", ang},
            {"intheta", tn},
            {"inphi", pn},
            {"format:", raw ? "theta\tphi\t[uA]" : "theta\tphi\tBSDF"},
        };
        rc = gn_pab_writer_open(&ps.w[k], path, keys, sizeof keys / sizeof keys[0], 1, &e);
    }
    gn_clock *clk = gn_clock_virtual_new(0);
    gn_sim_rig rig;
    int rig_open = 0;
    struct timespec w0, w1;
    clock_gettime(CLOCK_MONOTONIC, &w0);
    if (!rc && !(rc = gn_sim_rig_open(&rig, &cfg, sample, clk, &e)))
        rig_open = 1;
    long long total = 0;
    for (size_t k = 0; k < g.nstep && !rc; k++) {
        dark_acc d = {&ps, 0, 0};
        gn_exec_sink sink = {&ps, on_primary, NULL, NULL, NULL};
        if (g.step[k].kind == GN_STEP_DARK) {
            sink.ctx = &d;
            sink.dark = on_dark;
        }
        rc = gn_exec_step(&rig.instr, &cfg.model, &p, &g, k, &sink, &e);
        if (!rc && d.n)
            ps.dark = d.sum / (double)d.n;
    }
    if (rig_open) {
        gn_err se;
        gn_err_clear(&se);
        gn_instr_safe(&rig.instr, rc ? &se : &e);
    }
    clock_gettime(CLOCK_MONOTONIC, &w1);
    json_t *files = json_array();
    for (size_t k = 0; k < g.nscan; k++) {
        int crc = gn_pab_writer_close(ps.w[k], rc ? NULL : &e);
        if (!rc)
            rc = crc;
        total += ps.count[k];
        json_array_append_new(files, json_pack("{s:f,s:f,s:s#,s:I}", "theta_i",
                                               p.incident[g.scan[k].incident][0], "phi_i",
                                               p.incident[g.scan[k].incident][1], "hemisphere",
                                               g.scan[k].hemisphere == 'r' ? "r" : "t", 1,
                                               "samples", (json_int_t)ps.count[k]));
    }
    if (!rc) {
        double wall = (double)(w1.tv_sec - w0.tv_sec) + 1e-9 * (double)(w1.tv_nsec - w0.tv_nsec);
        if (json) {
            json_t *o = json_pack("{s:s,s:I,s:I,s:f,s:f,s:o}", "plan", plan_path, "samples",
                                  (json_int_t)total, "steps", (json_int_t)g.nstep, "simulated_s",
                                  gn_clock_now(clk), "wall_s", wall, "files", files);
            char *t = json_dumps(o, JSON_COMPACT | JSON_REAL_PRECISION(10));
            puts(t);
            free(t);
            json_decref(o);
            files = NULL;
        } else {
            printf("%lld samples in %zu steps, %.1f simulated s (%.2f s wall), files in %s\n",
                   total, g.nstep, gn_clock_now(clk), wall, out);
        }
    }
    json_decref(files);
    if (rig_open)
        gn_sim_rig_close(&rig);
    free(ps.w);
    free(ps.count);
    gn_clock_free(clk);
    gn_program_free(&g);
    gn_plan_free(&p);
    gn_sim_sample_free(sample);
    return rc ? cli_fail("sim", &e) : 0;
}
