/* cmd_report.c — `gonio report RUN --db DB --out DIR [--artifacts ADIR] [--quick] [--json]`:
 * the error-against-run-time report of a run (report/report.h): runs the post stages that
 * are missing or out of date (as `gonio process` does), then writes DIR/index.html,
 * DIR/report.md, DIR/report.json and the PNG plots. Prints where they are and the table;
 * --json the table as one object. Progress on stderr when it is a terminal. */
#include "cli.h"
#include "post.h"
#include "report.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char usage_text[] =
    "usage: gonio report RUN --db DB --out DIR [--artifacts ADIR] [--scene SCENE.json] [--quick]\n"
    "                    [--json]\n"
    "  Write the error-against-run-time report of run RUN: DIR/index.html (self-contained,\n"
    "  opens offline), DIR/report.md with the PNG plots beside it, DIR/report.json. Post\n"
    "  stages that have not run (or are out of date) are run first, as gonio process does.\n"
    "  --artifacts ADIR  where gonio process keeps the run's files (default: where its last\n"
    "                    fit went, else gonio-run-RUN)\n"
    "  --scene SCENE     the scene gonio process ran with: the stages run first are that\n"
    "                    scene's (without it, every export is made)\n"
    "  --quick           fewer budgets and smaller renders\n"
    "  --json            print the table as one JSON object\n";

static void progress(void *ctx, const char *step, double frac)
{
    int *on = ctx;
    if (!*on)
        return;
    fprintf(stderr, "\r\033[Kgonio report: %3.0f%% %s", 100 * frac, step);
    if (frac >= 1)
        fputs("\r\033[K", stderr);
    fflush(stderr);
}

static json_t *jnum(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static int print_json(const gn_report_result *r)
{
    json_t *rows = json_array(), *imgs = json_array();
    for (int k = 0; k < r->nrows; k++) {
        const gn_report_row *w = &r->row[k];
        json_array_append_new(
            rows, json_pack("{s:s,s:s,s:I,s:o,s:o,s:o,s:o,s:o,s:o,s:o}", "name", w->name, "what",
                            w->what, "bytes", (json_int_t)w->bytes, "seconds", jnum(w->seconds),
                            "rel_rms", jnum(w->rel_rms), "log_rms", jnum(w->log_rms),
                            "rel_rms_r", jnum(w->rel_rms_r), "log_rms_r", jnum(w->log_rms_r),
                            "rel_rms_t", jnum(w->rel_rms_t), "log_rms_t", jnum(w->log_rms_t)));
    }
    for (int k = 0; k < r->nimages; k++)
        json_array_append_new(imgs, json_string(r->image[k]));
    json_t *o = json_pack("{s:I,s:s,s:s,s:o,s:o,s:f}", "run", (json_int_t)r->run, "out",
                          r->out_dir, "artifacts", r->artifacts_dir, "table", rows, "images",
                          imgs, "seconds", r->seconds);
    char *t = o ? json_dumps(o, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
    json_decref(o);
    if (!t)
        return -1;
    puts(t);
    free(t);
    return 0;
}

int cmd_report(int argc, char **argv)
{
    const char *db = NULL, *out = NULL, *adir = NULL, *scene_p = NULL;
    int json = 0, quick = 0;
    cli_opt opts[] = {CLI_VAL("db", &db),           CLI_VAL("out", &out),
                      CLI_VAL("artifacts", &adir),  CLI_VAL("scene", &scene_p),
                      CLI_FLAG("quick", &quick),    CLI_FLAG("json", &json)};
    const char *pos[1];
    int npos = 0;
    int rc =
        cli_parse(argc, argv, 2, opts, sizeof opts / sizeof opts[0], pos, 1, &npos, usage_text);
    if (rc)
        return rc;
    long long run = 0;
    if (npos != 1 || cli_run_id(pos[0], &run))
        return cli_usage("report", usage_text, "expected one run id (a positive integer)");
    if (!db)
        return cli_usage("report", usage_text, "--db is required");
    if (!out)
        return cli_usage("report", usage_text, "--out is required");
    gn_err e;
    gn_err_clear(&e);
    gn_scene scene;
    if (scene_p && gn_scene_load(scene_p, &scene, &e))
        return cli_fail("report", &e);
    int on = isatty(2);
    gn_report_opts o = {.out_dir = out, .artifacts_dir = adir, .quick = quick,
                        .scene = scene_p ? &scene : NULL, .progress = progress,
                        .progress_ctx = &on};
    gn_report_result r;
    rc = gn_report(db, run, &o, &r, &e);
    gn_report_release_caches();
    if (on && rc)
        fputs("\r\033[K", stderr);
    if (rc)
        return cli_fail("report", &e);
    if (json) {
        if (print_json(&r)) {
            gn_err_set(&e, GN_ENOMEM, "%s: cannot encode the report as JSON", db);
            return cli_fail("report", &e);
        }
        return CLI_OK;
    }
    printf("run %lld: report in %s/index.html (%d images, %.1f s)\n", run, r.out_dir, r.nimages,
           r.seconds);
    printf("%-18s %12s %10s  %s\n", "representation", "bytes", "time s", "held-out rel-RMS");
    for (int k = 0; k < r.nrows; k++) {
        const gn_report_row *w = &r.row[k];
        char t[32] = "-", h[64] = "-";
        if (isfinite(w->seconds))
            snprintf(t, sizeof t, "%.3f", w->seconds);
        if (isfinite(w->rel_rms))
            snprintf(h, sizeof h, "%.4g", w->rel_rms);
        else if (isfinite(w->rel_rms_r))
            snprintf(h, sizeof h, "R %.4g%s", w->rel_rms_r, isfinite(w->rel_rms_t) ? "" : "");
        if (isfinite(w->rel_rms_t) && !isfinite(w->rel_rms))
            snprintf(h + strlen(h), sizeof h - strlen(h), " T %.4g", w->rel_rms_t);
        printf("%-18s %12lld %10s  %s\n", w->name, w->bytes, t, h);
    }
    return CLI_OK;
}
