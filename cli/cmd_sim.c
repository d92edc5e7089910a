/* cmd_sim.c — `gonio sim`: run standard pgII scans on the simulated instrument (virtual
 * clock) and write pab-opto files, one per incident direction and hemisphere, with a
 * summary of samples, simulated seconds and travel per axis. */
#include "cli.h"
#include "pabopto.h"
#include "sim.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static const char usage_text[] =
    "usage: gonio sim [--incident THETA,PHI]... [--hemisphere r|t|both] [--out PATH]\n"
    "                 [--config SIM.INI] [--seed N] [--no-peak] [--raw] [--json]\n"
    "                 [--track-step DEG] [--along-step DEG] [--peak-radius DEG]\n"
    "                 [--peak-step DEG]\n"
    "       gonio sim --plan PLAN [--out DIR] [--config SIM.INI] [--seed N] [--raw] [--json]\n"
    "  Run the standard scan (tracks 3 deg apart, 0.2 deg along, a 0.1 deg patch within\n"
    "  10 deg of the peak) for each incident direction (default 30,0) on the simulator\n"
    "  with its built-in instrument and sample (walter-iso parameters), or those of\n"
    "  --config. Hemisphere default: both if the sample transmits, else r.\n"
    "  --out FILE.txt  one output: that file; several: FILE_r_TT_PPP.txt, ...\n"
    "  --out DIR/      DIR/r_TT_PPP.txt, DIR/t_TT_PPP.txt (default: current directory)\n"
    "  --raw           write raw detector values (#format: theta phi [uA]) instead of\n"
    "                  BSDF normalised by the dark reading, the monitor and the scale\n"
    "  --json          print the summary as JSON: samples, simulated_s, travel_deg, files\n"
    "  --plan PLAN     run a measurement plan's program (as goniod does) instead; one file\n"
    "                  per scan in DIR: the same samples goniod stores for that plan\n"
    "       gonio sim --serve [--config SIM.INI] [--speed X] [--base-port N] [--json]\n"
    "  Serve the simulated instrument over the real protocols (gonio sim --serve --help)\n";

typedef struct out_ctx {
    gn_pab_writer *w;
    double dark, scale;
    int raw, front_out;
    long long samples, saturated, wrong_side;
} out_ctx;

static int put_readings(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    out_ctx *o = ctx;
    for (size_t k = 0; k < n; k++) {
        gn_angles a;
        gn_geom_to_sample(r[k].ax, &a);
        if ((a.theta_o <= 90) != o->front_out) {
            o->wrong_side++;
            continue;
        }
        if (r[k].flags & GN_READ_SATURATED)
            o->saturated++;
        double v = r[k].value;
        if (!o->raw) {
            double mon = isfinite(r[k].monitor) && r[k].monitor > 0 ? r[k].monitor : 1.0;
            v = (v - o->dark) / (o->scale * mon * fabs(cos(a.theta_o * M_PI / 180)));
        }
        gn_pab_sample s = {a.theta_o, a.phi_o, {v, 0, 0}, 0};
        int rc = gn_pab_writer_put(o->w, &s, e);
        if (rc)
            return rc;
        o->samples++;
    }
    return 0;
}


/* Output path for (θi, φi, hemisphere) under the --out rule in the usage text. */
static int out_path(char *buf, size_t n, const char *out, int single, int hemi, double ti,
                    double pi, gn_err *e)
{
    char tn[40], pn[40];
    cli_angle_name(tn, sizeof tn, ti, 2);
    cli_angle_name(pn, sizeof pn, pi, 3);
    size_t len = strlen(out);
    int is_file = len > 4 && strcmp(out + len - 4, ".txt") == 0;
    if (is_file && single)
        snprintf(buf, n, "%s", out);
    else if (is_file)
        snprintf(buf, n, "%.*s_%c_%s_%s.txt", (int)(len - 4), out, hemi, tn, pn);
    else {
        if (mkdir(out, 0777) != 0 && errno != EEXIST)
            return gn_err_set(e, GN_EIO, "%s: cannot create directory: %s", out,
                              strerror(errno));
        snprintf(buf, n, "%s/%c_%s_%s.txt", out, hemi, tn, pn);
    }
    return 0;
}

static int parse_num(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return end == s || *end || errno || !isfinite(*v) ? -1 : 0;
}

int cmd_sim(int argc, char **argv)
{
    for (int k = 2; k < argc; k++)
        if (strcmp(argv[k], "--serve") == 0)
            return cmd_sim_serve(argc, argv);
    const char *incident[256];
    int nincident = 0, json = 0, no_peak = 0, raw = 0;
    const char *hemi_s = NULL, *out = ".", *config = NULL, *seed_s = NULL;
    const char *track_s = NULL, *along_s = NULL, *pr_s = NULL, *ps_s = NULL, *plan = NULL;
    cli_opt opts[] = {CLI_LIST("incident", incident, &nincident, 256),
                      CLI_VAL("hemisphere", &hemi_s), CLI_VAL("out", &out),
                      CLI_VAL("config", &config), CLI_VAL("seed", &seed_s),
                      CLI_FLAG("no-peak", &no_peak), CLI_FLAG("raw", &raw),
                      CLI_FLAG("json", &json), CLI_VAL("track-step", &track_s),
                      CLI_VAL("along-step", &along_s), CLI_VAL("peak-radius", &pr_s),
                      CLI_VAL("peak-step", &ps_s), CLI_VAL("plan", &plan)};
    const char *pos[8];
    int npos = 0;
    int rc = cli_parse(argc, argv, 2, opts, sizeof opts / sizeof opts[0], pos, 8, &npos,
                       usage_text);
    if (rc)
        return rc;
    if (npos)
        return cli_usage("sim", usage_text, "unexpected argument");
    if (plan) {
        if (nincident || hemi_s || track_s || along_s || pr_s || ps_s || no_peak)
            return cli_usage("sim", usage_text, "--plan takes the scan from the plan");
        return cmd_sim_plan(plan, config, seed_s, out, raw, json);
    }
    double inc[256][2];
    if (nincident == 0)
        inc[0][0] = 30, inc[0][1] = 0, nincident = 1;
    for (int k = 0; k < nincident && incident[0]; k++) {
        if (k >= 256 || !incident[k])
            break;
        if (sscanf(incident[k], "%lf,%lf", &inc[k][0], &inc[k][1]) != 2 ||
            !(inc[k][0] >= 0 && inc[k][0] <= 180) || !isfinite(inc[k][1])) {
            char msg[160];
            snprintf(msg, sizeof msg, "--incident '%s': expected THETA,PHI with 0 <= THETA <= 180",
                     incident[k]);
            return cli_usage("sim", usage_text, msg);
        }
    }
    gn_scan_cfg sc;
    gn_scan_cfg_default(&sc);
    sc.peak = !no_peak;
    struct {
        const char *s, *name;
        double *dst;
    } nums[] = {{track_s, "track-step", &sc.track_step}, {along_s, "along-step", &sc.along_step},
                {pr_s, "peak-radius", &sc.peak_radius}, {ps_s, "peak-step", &sc.peak_step}};
    for (size_t k = 0; k < sizeof nums / sizeof nums[0]; k++)
        if (nums[k].s && (parse_num(nums[k].s, nums[k].dst) || !(*nums[k].dst > 0))) {
            char msg[160];
            snprintf(msg, sizeof msg, "--%s '%s': expected a positive number", nums[k].name,
                     nums[k].s);
            return cli_usage("sim", usage_text, msg);
        }

    gn_err e;
    gn_err_clear(&e);
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    gn_sim_sample *sample = gn_sim_sample_new();
    gn_clock *clk = gn_clock_virtual_new(0);
    gn_sim_rig rig = {0};
    int rig_open = 0;
    json_t *files = json_array();
    long long total = 0, sat = 0;
    double dark = 0;
    size_t skipped[5] = {0};
    struct timespec w0, w1;
    clock_gettime(CLOCK_MONOTONIC, &w0);
    if (!sample || !clk) {
        rc = gn_err_set(&e, GN_ENOMEM, "out of memory");
        goto out;
    }
    if (config && (rc = gn_sim_config_load(&cfg, config, gn_sim_sample_kv, sample, &e)))
        goto out;
    if (seed_s) {
        char *end;
        unsigned long long sd = strtoull(seed_s, &end, 10);
        if (end == seed_s || *end) {
            rc = cli_usage("sim", usage_text, "--seed: expected a non-negative integer");
            goto usage;
        }
        cfg.seed = sd;
    }
    if ((rc = gn_sim_sample_ready(sample, &e)))
        goto out;
    int hemis[2], nh = 0;
    if (!hemi_s)
        hemi_s = gn_sim_sample_transmits(sample) ? "both" : "r";
    if (strcmp(hemi_s, "r") == 0 || strcmp(hemi_s, "both") == 0)
        hemis[nh++] = 'r';
    if (strcmp(hemi_s, "t") == 0 || strcmp(hemi_s, "both") == 0)
        hemis[nh++] = 't';
    if (!nh) {
        rc = cli_usage("sim", usage_text, "--hemisphere: expected r, t or both");
        goto usage;
    }
    if ((rc = gn_sim_rig_open(&rig, &cfg, sample, clk, &e)))
        goto out;
    rig_open = 1;
    gn_detector_cfg dcfg = {.gain = -1, .integ = 1e-3, .rate_hz = sc.rate_hz};
    if ((rc = gn_instr_prepare(&rig.instr, &dcfg, 200, &dark, &e)))
        goto out;
    char desc[256];
    gn_sim_sample_describe(sample, desc, sizeof desc);
    int single = nincident * nh == 1;
    for (int k = 0; k < nincident && !rc; k++) {
        for (int h = 0; h < nh && !rc; h++) {
            gn_scan scan;
            if ((rc = gn_scan_build(&scan, &sc, &cfg.model, inc[k][0], inc[k][1], hemis[h], &e)))
                break;
            rc = gn_scan_order(&scan, cfg.model.axis, rig.instr.last, &e);
            for (int j = 0; j < 5; j++)
                skipped[j] += scan.skipped[j];
            char path[4096], ti[40], pi[40], ang[90], seed[32];
            if (!rc)
                rc = out_path(path, sizeof path, out, single, hemis[h], inc[k][0], inc[k][1], &e);
            gn_fmt_double(ti, sizeof ti, inc[k][0]);
            gn_fmt_double(pi, sizeof pi, inc[k][1]);
            snprintf(ang, sizeof ang, "%s\t%s", ti, pi);
            snprintf(seed, sizeof seed, "%llu", (unsigned long long)cfg.seed);
            gn_pab_key keys[] = {
                {"pgII", raw ? "[uA] data, simulated by gonio sim" : "[BSDF] data, simulated by gonio sim"},
                {"sample_name", "\"gonio_sim\""},
                {"sample_label", "\"sim\""},
                {"comment", desc},
                {"gonio_seed", seed},
                {"incident_angle", ang},
                {"intheta", ti},
                {"inphi", pi},
                {"format:", raw ? "theta\tphi\t[uA]" : "theta\tphi\tBSDF"},
            };
            out_ctx oc = {.dark = dark, .scale = cfg.det.scale, .raw = raw,
                          .front_out = hemis[h] == 'r' ? inc[k][0] <= 90 : inc[k][0] > 90};
            if (!rc)
                rc = gn_pab_writer_open(&oc.w, path, keys, sizeof keys / sizeof keys[0], 1, &e);
            if (!rc)
                rc = gn_instr_run_scan(&rig.instr, &cfg.model.reach, &scan, put_readings, &oc, &e);
            int crc = gn_pab_writer_close(oc.w, rc ? NULL : &e);
            if (!rc)
                rc = crc;
            gn_scan_free(&scan);
            total += oc.samples;
            sat += oc.saturated;
            if (!rc)
                json_array_append_new(files, json_pack("{s:s,s:f,s:f,s:s#,s:I}", "file", path,
                                                       "theta_i", inc[k][0], "phi_i", inc[k][1],
                                                       "hemisphere", hemis[h] == 'r' ? "r" : "t",
                                                       1, "samples", (json_int_t)oc.samples));
        }
    }
out:
    if (rig_open) {
        gn_err se;
        gn_err_clear(&se);
        int src = gn_instr_safe(&rig.instr, rc ? &se : &e);
        if (!rc)
            rc = src;
    }
    clock_gettime(CLOCK_MONOTONIC, &w1);
    if (!rc) {
        double wall = (double)(w1.tv_sec - w0.tv_sec) + 1e-9 * (double)(w1.tv_nsec - w0.tv_nsec);
        double simt = gn_clock_now(clk);
        json_t *travel = json_object();
        for (int k = 0; k < GN_NAXES; k++)
            json_object_set_new(travel, gn_axis_names[k], json_real(rig.instr.travel[k]));
        json_t *sk = json_pack("{s:I,s:I,s:I,s:I}", "shadow", (json_int_t)skipped[GN_REACH_SHADOW],
                               "grazing", (json_int_t)skipped[GN_REACH_GRAZING], "column",
                               (json_int_t)skipped[GN_REACH_COLUMN], "zone",
                               (json_int_t)skipped[GN_REACH_ZONE]);
        if (json) {
            json_t *o = json_pack("{s:I,s:f,s:f,s:f,s:o,s:o,s:I,s:f,s:o}", "samples",
                                  (json_int_t)total, "simulated_s", simt, "wall_s", wall,
                                  "speedup", wall > 0 ? simt / wall : 0.0, "travel_deg", travel,
                                  "skipped", sk, "saturated", (json_int_t)sat, "dark_uA", dark,
                                  "files", files);
            char *txt = json_dumps(o, JSON_COMPACT | JSON_REAL_PRECISION(10));
            puts(txt);
            free(txt);
            json_decref(o);
            files = NULL;
        } else {
            size_t i;
            json_t *f;
            json_array_foreach(files, i, f) printf(
                "%s\t%lld\n", json_string_value(json_object_get(f, "file")),
                (long long)json_integer_value(json_object_get(f, "samples")));
            printf("%lld samples, %.1f simulated s (%.3f s wall); travel deg: %.1f %.1f %.1f %.1f\n",
                   total, simt, wall, rig.instr.travel[0], rig.instr.travel[1],
                   rig.instr.travel[2], rig.instr.travel[3]);
            json_decref(travel);
            json_decref(sk);
        }
    }
usage:
    json_decref(files);
    if (rig_open)
        gn_sim_rig_close(&rig);
    gn_sim_sample_free(sample);
    gn_clock_free(clk);
    if (rc == CLI_USAGE)
        return rc;
    return rc ? cli_fail("sim", &e) : 0;
}
