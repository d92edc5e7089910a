/* cmd_process.c — `gonio process RUN --db DB [--out DIR] [--export T]... [--scene
 * SCENE.json] [--force] [--json]`: the post stages of a run in order (post/post.h:
 * normalise, Walter fit, renderer exports, interpolant, tensor tree; with a scene spec only
 * what the scene needs), each stored as artifacts of the run and skipped when its inputs are
 * unchanged. Prints a table of the stages (ran / unchanged / not needed, wall seconds,
 * peak RSS, key figure) and the recovered Walter parameters; --json the same as one
 * object. Progress on stderr when it is a terminal. */
#include "cli.h"
#include "export.h"
#include "fit.h"
#include "post.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char usage_text[] =
    "usage: gonio process RUN --db DB [--out DIR] [--export radiance|mitsuba|pbrt|gltf|all]...\n"
    "                     [--scene SCENE.json] [--tree-budget B] [--max-tree-bytes N]\n"
    "                     [--force] [--json]\n"
    "  Run the post stages of run RUN in order: normalise (goniod captures; an imported,\n"
    "  already normalised run skips it), the Walter fit (gonio fit walter's defaults) and\n"
    "  its renderer exports. Each stage's results are stored as artifacts of the run with\n"
    "  their figures; a stage whose inputs and options are unchanged and whose outputs\n"
    "  still exist is skipped (\"unchanged\").\n"
    "  --out DIR   fit.json and export/ go here (default gonio-run-RUN in the current directory)\n"
    "  --export T  renderer targets (repeatable; default all)\n"
    "  --scene S   a scene spec (README \"Scene spec\"): only its components, renderers and\n"
    "              error budget; the tensor tree only for radiance; artifacts it does not\n"
    "              need are removed (not with --export)\n"
    "  --tree-budget B     without a scene: the tensor trees' error budget (default 0.05)\n"
    "  --max-tree-bytes N  without a scene: the RADIANCE export tree's cap per component\n"
    "                      (default 440000)\n"
    "  --force     run every stage again\n"
    "  --json      print the stages and the parameters as one JSON object\n";

typedef struct prog {
    int on;
    int spin;
} prog;

static void progress(void *ctx, int event, const char *stage, const char *sub, double frac,
                     gn_stage_status status, double seconds)
{
    prog *p = ctx;
    if (!p->on)
        return;
    static const char spin[] = "|/-\\";
    if (event == 0)
        fprintf(stderr, "\r\033[Kgonio process: %-9s ...", stage);
    else if (event == 2)
        fprintf(stderr, "\r\033[Kgonio process: %-9s %c %s %3.0f%%", stage, spin[p->spin++ % 4],
                sub ? sub : "", 100 * frac);
    else
        fprintf(stderr, "\r\033[Kgonio process: %-9s %s (%.2f s)\n", stage,
                gn_stage_status_name(status), seconds);
    fflush(stderr);
}

/* The export targets as bits; -1 with *bad the first unknown name. */
static int parse_exports(const char **v, int n, unsigned *mask, const char **bad)
{
    gn_err e;
    *mask = 0;
    for (int k = 0; k < n; k++) {
        gn_export_target t;
        gn_err_clear(&e);
        if (strcmp(v[k], "all") == 0)
            *mask |= GN_PROCESS_EXPORT_ALL;
        else if (gn_export_target_from_name(v[k], &t, &e) == 0)
            *mask |= 1u << t;
        else {
            *bad = v[k];
            return -1;
        }
    }
    return 0;
}

static json_t *params_of(const char *fit_json)
{
    json_error_t je;
    json_t *o = fit_json ? json_loads(fit_json, 0, &je) : NULL;
    json_t *p = json_object_get(o, "parameters");
    json_incref(p);
    json_decref(o);
    return p;
}

static void fmt_rss(char *buf, size_t n, long kb)
{
    if (kb < 0)
        snprintf(buf, n, "-");
    else
        snprintf(buf, n, "%.1f MB", kb / 1024.0);
}

static void print_table(const gn_process_report *r)
{
    printf("run %lld: %d stages, outputs in %s\n", (long long)r->run, r->nstages, r->out_dir);
    printf("%-10s %-10s %8s %10s  %s\n", "stage", "status", "wall s", "peak RSS", "figure");
    for (int k = 0; k < r->nstages; k++) {
        const gn_stage_report *s = &r->stage[k];
        char rss[32], wall[32];
        if (s->status == GN_STAGE_NOT_NEEDED) {
            snprintf(rss, sizeof rss, "-");
            snprintf(wall, sizeof wall, "-");
        } else {
            fmt_rss(rss, sizeof rss, s->peak_rss_kb);
            snprintf(wall, sizeof wall, "%.3f", s->wall_s);
        }
        printf("%-10s %-10s %8s %10s  %s\n", s->name, gn_stage_status_name(s->status), wall, rss,
               s->figure);
    }
    json_t *p = params_of(r->fit_json);
    if (p) {
        printf("walter:");
        static const char *const keys[] = {"kd",  "ksr",     "f0r",   "alpha_r", "kst",
                                           "f0t", "alpha_t", "eta_i", "eta_o",   "kdt"};
        for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
            json_t *v = json_object_get(p, keys[k]);
            if (json_is_number(v))
                printf(" %s %.6g", keys[k], json_number_value(v));
        }
        printf("\n");
    }
    json_decref(p);
    printf("%lld artifacts added", (long long)r->artifacts_added);
    if (r->artifacts_removed)
        printf(", %lld removed (not needed by the scene)", (long long)r->artifacts_removed);
    printf("\n");
}

static int print_json(const gn_process_report *r)
{
    json_t *st = json_array();
    for (int k = 0; k < r->nstages; k++) {
        const gn_stage_report *s = &r->stage[k];
        json_error_t je;
        json_t *m = s->metrics ? json_loads(s->metrics, 0, &je) : NULL;
        json_t *o = json_pack(
            "{s:s,s:s,s:s,s:s,s:f,s:I,s:I,s:I,s:i,s:o}", "name", s->name, "status",
            gn_stage_status_name(s->status), "input_hash", s->input_hash, "figure", s->figure,
            "wall_s", s->wall_s, "peak_rss_kb", (json_int_t)s->peak_rss_kb, "first_artifact",
            (json_int_t)s->first_artifact, "last_artifact", (json_int_t)s->last_artifact,
            "artifacts", s->nartifacts, "metrics", m ? m : json_null());
        if (s->note[0])
            json_object_set_new(o, "note", json_string(s->note));
        json_array_append_new(st, o);
    }
    json_t *p = params_of(r->fit_json);
    json_t *o = json_pack("{s:I,s:s,s:o,s:o,s:I,s:I}", "run", (json_int_t)r->run, "out",
                          r->out_dir, "stages", st, "parameters", p ? p : json_null(),
                          "artifacts_added", (json_int_t)r->artifacts_added, "artifacts_removed",
                          (json_int_t)r->artifacts_removed);
    char *txt = o ? json_dumps(o, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
    json_decref(o);
    if (!txt)
        return -1;
    puts(txt);
    free(txt);
    return 0;
}

int cmd_process(int argc, char **argv)
{
    const char *db = NULL, *out = NULL, *scene_path = NULL, *tbudget = NULL, *tbytes = NULL;
    const char *exports[8];
    int nexports = 0, force = 0, json = 0;
    cli_opt opts[] = {CLI_VAL("db", &db), CLI_VAL("out", &out),
                      CLI_LIST("export", exports, &nexports, 8), CLI_VAL("scene", &scene_path),
                      CLI_VAL("tree-budget", &tbudget), CLI_VAL("max-tree-bytes", &tbytes),
                      CLI_FLAG("force", &force),
                      CLI_FLAG("json", &json)};
    const char *pos[1];
    int npos = 0;
    int rc =
        cli_parse(argc, argv, 2, opts, sizeof opts / sizeof opts[0], pos, 1, &npos, usage_text);
    if (rc)
        return rc;
    long long run = 0;
    unsigned mask = 0;
    if (npos != 1 || cli_run_id(pos[0], &run))
        return cli_usage("process", usage_text, "expected one run id (a positive integer)");
    if (!db)
        return cli_usage("process", usage_text, "--db is required");
    const char *badx = NULL;
    if (parse_exports(exports, nexports, &mask, &badx)) {
        fprintf(stderr,
                "gonio process: --export %s: expected radiance, mitsuba, pbrt, gltf or all\n",
                badx);
        return CLI_USAGE;
    }
    if (scene_path && nexports)
        return cli_usage("process", usage_text,
                         "--scene and --export exclude each other (the scene names its renderers)");
    if (scene_path && (tbudget || tbytes))
        return cli_usage("process", usage_text,
                         "--scene and --tree-budget/--max-tree-bytes exclude each other (the "
                         "scene has error_budget and max_tree_bytes)");
    double tb = 0;
    long long tn = 0;
    char *end = NULL;
    if (tbudget && (tb = strtod(tbudget, &end), !end || *end || !(tb > 0 && tb <= 1)))
        return cli_usage("process", usage_text, "--tree-budget: expected a number in (0, 1]");
    if (tbytes && (tn = strtoll(tbytes, &end, 10), !end || *end || tn < 10000 || tn > 1000000000))
        return cli_usage("process", usage_text,
                         "--max-tree-bytes: expected an integer from 10000 to 1000000000");
    gn_err e;
    gn_err_clear(&e);
    gn_scene scene;
    if (scene_path && gn_scene_load(scene_path, &scene, &e))
        return cli_fail("process", &e);
    char defout[64];
    if (!out) {
        snprintf(defout, sizeof defout, "gonio-run-%lld", run);
        out = defout;
    }
    prog pr = {isatty(2), 0};
    gn_process_opts o = {
        .out_dir = out,
        .exports = mask,
        .force = force,
        .scene = scene_path ? &scene : NULL,
        .tree_budget = tb,
        .tree_max_bytes = (size_t)tn,
        .progress = progress,
        .progress_ctx = &pr};
    gn_process_report r;
    rc = gn_process(db, run, &o, &r, &e);
    if (pr.on && rc)
        fputs("\r\033[K", stderr);
    if (rc) {
        gn_process_report_free(&r);
        return cli_fail("process", &e);
    }
    if (json)
        rc = print_json(&r);
    else
        print_table(&r);
    gn_process_report_free(&r);
    if (rc) {
        gn_err_set(&e, GN_ENOMEM, "%s: cannot encode the report as JSON", db);
        return cli_fail("process", &e);
    }
    return CLI_OK;
}
