/* cmd_fit.c — `gonio fit walter (--db DB --run RUN | FILES...)`: load normalised samples
 * from a session run or Mountain files, weight them by solid angle, hold a fraction out,
 * fit the Walter 2007 model in its well-posed form (fit/fit.h) and write the fit as JSON
 * (--out, --json) with a short summary, flags included; optional renderer exports. Progress
 * goes to stderr when it is a terminal. Exit 0 with a fit (flags do not fail it), 1 on
 * failure, 2 on usage errors. */
#include "input.h"
#include "export.h"
#include "fit.h"

#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char usage_text[] =
    "usage: gonio fit walter (--db DB --run RUN | FILES...) [--out FIT.json] [--json]\n"
    "                 [--variant physical|cal|thin|auto] [--metric log|cosl2|rel]\n"
    "                 [--holdout F] [--grazing DEG] [--starts K] [--no-polish] [--robust S]\n"
    "                 [--no-kdt] [--f0r F] [--resolution DEG] [--subsample N] [--knn K]\n"
    "                 [--threads N] [--export radiance|mitsuba|pbrt|gltf|all --export-dir D]\n"
    "                 [--include-flagged] [--quiet]\n"
    "  Fit Lambert + GGX reflection + GGX transmission (Walter et al. 2007) to normalised\n"
    "  samples: nonlinear (alpha_r, alpha_t, eta) bounded, linear coefficients >= 0 by exact\n"
    "  NNLS, log-spaced grid, >= 4 starts (Ceres, trust region), log-metric polish.\n"
    "  --out F        write the fit as JSON to F        --json   print the JSON on stdout\n"
    "  --variant V    physical (default), cal (RADIANCE WalterBSDF.cal), thin (thin sheet),\n"
    "                 auto (lowest held-out log-RMS of the three)\n"
    "  --metric M     of the projected stage: log (default), cosl2, rel\n"
    "  --holdout F    fraction held out for the error figures (default 0.1)\n"
    "  --grazing DEG  drop samples with theta_i or theta_o beyond DEG\n"
    "  --starts K     distinct grid starts (default 4, at least 4)\n"
    "  --no-polish    skip the log polish     --robust S  Cauchy loss of scale S in the polish\n"
    "  --no-kdt       no diffuse transmission column\n"
    "  --f0r F        f0r used when the data cannot determine it (default 0.04)\n"
    "  --resolution D instrument angular resolution in degrees (default 0.0573)\n"
    "  --subsample N  samples for grid and starts (default 40000, 0 = all)\n"
    "  --knn K        neighbours of the solid-angle weights (default 8)\n"
    "  --export T     write an export (repeatable; all = every target) into --export-dir\n"
    "  --include-flagged  also fit samples flagged saturated, after-resume or incomplete\n";

static void progress(void *ctx, const char *stage, double f)
{
    (void)ctx;
    fprintf(stderr, "\rgonio fit: %-10s %3.0f%%", stage, 100.0 * f);
    if (strcmp(stage, "done") == 0)
        fputc('\n', stderr);
    fflush(stderr);
}

static void summary(const gn_fit_result *r, const gn_fit_data *d)
{
    const gn_walter_params *p = &r->params;
    printf("model %s (variant %s), %zu samples (%zu fitted, %zu held out), %.2f s\n",
           gn_model_name(p->model), gn_fit_variant_name(r->variant), d->n, r->n_train, r->held.n,
           r->seconds);
    printf("kd %.6g  ksr %.6g  f0r %.6g%s  alpha_r %.6g\n", p->kd, p->ksr, p->f0r,
           r->f0r_fixed ? " (fixed)" : "", p->alpha_r);
    if (r->active[GN_FP_ALPHA_T])
        printf("kst %.6g  f0t %.6g (rule)  alpha_t %.6g  eta_i 1  eta_o %.6g%s  kdt %.6g\n",
               p->kst, p->f0t, p->alpha_t, p->eta_o,
               r->variant == GN_FIT_THIN ? " (unused)" : "", p->kdt);
    if (r->held.n)
        printf("held-out rel-RMS %.4g  log-RMS %.4g\n", r->held.rel_rms, r->held.log_rms);
    printf("train    rel-RMS %.4g  log-RMS %.4g\n", r->train.rel_rms, r->train.log_rms);
    if (d->dropped_flagged)
        printf("left out %zu flagged samples (saturated, after resume, incomplete; "
               "--include-flagged keeps them)\n", d->dropped_flagged);
    for (int k = 0; k < r->nnotes; k++)
        printf("flag %s\n", r->notes[k]);
}

int cmd_fit(int argc, char **argv)
{
    const char *db = NULL, *run_s = NULL, *out = NULL, *variant = NULL, *metric = NULL;
    const char *holdout = NULL, *grazing = NULL, *starts = NULL, *robust = NULL, *f0r = NULL;
    const char *resol = NULL, *subs = NULL, *knn = NULL, *threads = NULL, *exdir = NULL;
    const char *exports[8];
    int nexports = 0, json = 0, nopolish = 0, nokdt = 0, quiet = 0, inclflag = 0;
    cli_opt opts[] = {CLI_VAL("db", &db),           CLI_VAL("run", &run_s),
                      CLI_VAL("out", &out),         CLI_FLAG("json", &json),
                      CLI_VAL("variant", &variant), CLI_VAL("metric", &metric),
                      CLI_VAL("holdout", &holdout), CLI_VAL("grazing", &grazing),
                      CLI_VAL("starts", &starts),   CLI_FLAG("no-polish", &nopolish),
                      CLI_VAL("robust", &robust),   CLI_FLAG("no-kdt", &nokdt),
                      CLI_VAL("f0r", &f0r),         CLI_VAL("resolution", &resol),
                      CLI_VAL("subsample", &subs),  CLI_VAL("knn", &knn),
                      CLI_VAL("threads", &threads), CLI_LIST("export", exports, &nexports, 8),
                      CLI_VAL("export-dir", &exdir), CLI_FLAG("quiet", &quiet),
                      CLI_FLAG("include-flagged", &inclflag)};
    const char **pos = malloc((size_t)(argc + 1) * sizeof *pos);
    if (!pos)
        return CLI_FAIL;
    int npos = 0;
    int rc = cli_parse(argc, argv, 2, opts, sizeof opts / sizeof opts[0], pos, argc, &npos,
                       usage_text);
    if (rc) {
        free(pos);
        return rc;
    }
    gn_err e;
    gn_err_clear(&e);
    gn_fit_opts o;
    gn_fit_opts_default(&o);
    double hold = 0.1, graz = 90, ns = 4, rob = 0, f0 = o.f0r_fixed, res = o.resolution_deg;
    double sub = (double)o.subsample, kn = 8, th = o.nthreads;
    long long run = 0;
    const char *bad = NULL;
    if (npos < 1 || strcmp(pos[0], "walter") != 0)
        bad = "missing or unknown model (walter)";
    else if (db && (!run_s || cli_run_id(run_s, &run)))
        bad = "--db needs --run RUN (a positive integer)";
    else if (!db && run_s)
        bad = "--run needs --db DB";
    else if (db && npos > 1)
        bad = "give --db/--run or files, not both";
    else if (!db && npos < 2)
        bad = "no input: --db DB --run RUN or Mountain files";
    else if (variant && gn_fit_variant_from_name(variant, &o.variant, &e))
        bad = "--variant: physical, cal, thin or auto";
    else if (metric && gn_fit_metric_from_name(metric, &o.metric, &e))
        bad = "--metric: log, cosl2 or rel";
    else if (cli_num(holdout, 0, 0.9, &hold) || cli_num(grazing, 1, 90, &graz) ||
             cli_num(starts, 4, GN_FIT_MAX_STARTS, &ns) || cli_num(robust, 0, 10, &rob) ||
             cli_num(f0r, 0, 1, &f0) || cli_num(resol, 0, 10, &res) ||
             cli_num(subs, 0, 1e12, &sub) || cli_num(knn, 1, 32, &kn) ||
             cli_num(threads, 1, 8, &th))
        bad = "a numeric option is out of range (see --help)";
    else if (nexports && !exdir)
        bad = "--export needs --export-dir D";
    gn_export_target targets[4];
    int ntargets = 0;
    for (int k = 0; k < nexports && !bad; k++) {
        if (strcmp(exports[k], "all") == 0) {
            for (int t = 0; t < 4; t++)
                targets[t] = (gn_export_target)t;
            ntargets = 4;
        } else if (ntargets < 4 && gn_export_target_from_name(exports[k], &targets[ntargets], &e) == 0) {
            ntargets++;
        } else {
            bad = "--export: radiance, mitsuba, pbrt, gltf or all";
        }
    }
    if (bad) {
        free(pos);
        return cli_usage("fit", usage_text, bad);
    }
    o.nstarts = (int)ns;
    o.polish = !nopolish;
    o.robust_scale = rob;
    o.kdt = nokdt ? 0 : -1;
    o.f0r_fixed = f0;
    o.resolution_deg = res;
    o.subsample = (size_t)sub;
    o.nthreads = (int)th;
    o.include_flagged = inclflag;
    if (!quiet && isatty(2))
        o.progress = progress;

    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_result r;
    memset(&r, 0, sizeof r);
    if (db)
        rc = gn_fit_data_load_store_flags(&d, db, run,
                                          o.include_flagged ? 0u : GN_FIT_SKIP_FLAGS, &e);
    for (int k = 1; k < npos && !rc; k++)
        rc = gn_fit_data_load_pab(&d, pos[k], &e);
    free(pos);
    if (!rc)
        gn_fit_data_cut_grazing(&d, graz);
    if (!rc)
        rc = gn_fit_data_weights(&d, (int)kn, &e);
    if (!rc)
        gn_fit_data_hold_out(&d, hold, 1);
    if (!rc)
        rc = gn_fit_walter(&d, &o, &r, &e);
    if (!rc && out)
        rc = gn_fit_json_write(&r, &d, out, &e);
    if (!rc && nexports && mkdir(exdir, 0777) != 0 && errno != EEXIST)
        rc = gn_err_set(&e, GN_EIO, "%s: cannot create directory: %s", exdir, strerror(errno));
    for (int k = 0; k < ntargets && !rc; k++) {
        char *notes = NULL;
        gn_export_repr rep = {GN_EXPORT_FIT, &r, NULL};
        gn_export_files fl;
        rc = gn_export_repr_write(&rep, targets[k], exdir, "walter", NULL, &fl, &notes, &e);
        if (!rc && !json) {
            printf("export %s:", gn_export_target_name(targets[k]));
            for (int f = 0; f < fl.n; f++)
                printf(" %s/%s", exdir, fl.name[f]);
            printf("\n");
        }
        if (!rc && notes && !json)
            printf("export %s: not representable:\n%s", gn_export_target_name(targets[k]), notes);
        free(notes);
    }
    if (!rc) {
        if (json)
            rc = gn_fit_json_write(&r, &d, "-", &e);
        else
            summary(&r, &d);
    }
    gn_fit_result_free(&r);
    gn_fit_data_free(&d);
    return rc ? cli_fail("fit", &e) : CLI_OK;
}
