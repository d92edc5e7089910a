/* process.c — the stage runner behind `gonio process` (post.h has the contract). The
 * stage table below is the whole chain: a new stage is one entry (name, input hash, run,
 * optional output hash, key figure), run in table order. For each stage the runner
 * computes the input hash, loads the stage's latest artifacts (the rows of its last
 * execution: metrics.part [k, n] numbers them), and skips the stage when their
 * input_hash is the same, every file they name still exists inside this invocation's
 * output directory and (if the stage has one) its output hash still matches; otherwise it
 * runs the stage, measures wall time and peak RSS (getrusage), and writes the rows in one
 * transaction. */
#include "export.h"
#include "stage.h"

#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

static const proc_stage stages[] = {
    {"normalise", proc_normalise_hash, proc_normalise_run, proc_normalise_output,
     proc_normalise_figure},
    {"fit", proc_fit_hash, proc_fit_run, NULL, proc_fit_figure},
    {"export", proc_export_hash, proc_export_run, NULL, proc_export_figure},
    {"interp", proc_interp_hash, proc_interp_run, NULL, proc_interp_figure},
    {"ttree", proc_ttree_hash, proc_ttree_run, NULL, proc_ttree_figure},
};
#define NSTAGES ((int)(sizeof stages / sizeof stages[0]))

const char *gn_stage_status_name(gn_stage_status s)
{
    return s == GN_STAGE_RAN ? "ran" : s == GN_STAGE_UNCHANGED ? "unchanged" : "not needed";
}

const proc_latest *proc_done(const proc_ctx *c, const char *stage)
{
    for (int k = 0; k < c->ndone; k++)
        if (strcmp(c->done_name[k], stage) == 0)
            return &c->done[k];
    return NULL;
}

static void latest_free(proc_latest *l)
{
    json_decref(l->rows);
    free(l->content);
    memset(l, 0, sizeof *l);
}

typedef struct load_ctx {
    proc_latest *l;
    int bad;
} load_ctx;

/* Collect rows; a row with part [0, n] starts a new execution. */
static int on_artifact(void *ctx, const gn_artifact_info *ai)
{
    load_ctx *x = ctx;
    proc_latest *l = x->l;
    json_error_t je;
    json_t *m = ai->metrics ? json_loads(ai->metrics, 0, &je) : NULL;
    json_t *part = json_object_get(m, "part");
    if (json_integer_value(json_array_get(part, 0)) == 0) {
        latest_free(l);
        l->rows = json_array();
        l->first = ai->id;
        l->wall_s = ai->wall_s;
        l->peak_rss_kb = ai->peak_rss_kb;
    }
    if (!l->rows) {
        json_decref(m);
        return 0;
    }
    json_array_append_new(l->rows, json_pack("{s:s,s:s?,s:o}", "kind", ai->kind, "path", ai->path,
                                             "metrics", m ? m : json_object()));
    if (ai->content && !l->content) {
        l->content = malloc(ai->content_len + 1);
        if (!l->content)
            return GN_ENOMEM;
        memcpy(l->content, ai->content, ai->content_len);
        l->content[ai->content_len] = 0;
    }
    l->last = ai->id;
    l->n++;
    return 0;
}

static int load_latest(proc_ctx *c, const char *stage, proc_latest *l, gn_err *e)
{
    memset(l, 0, sizeof *l);
    load_ctx x = {l, 0};
    int rc = gn_store_artifacts(c->s, c->run, stage, on_artifact, &x, e);
    if (rc == GN_ENOMEM)
        gn_err_set(e, rc, "run %lld: out of memory reading artifacts", (long long)c->run);
    /* an execution whose rows are not all there is no execution */
    if (!rc && l->rows) {
        json_t *part =
            json_object_get(json_object_get(json_array_get(l->rows, 0), "metrics"), "part");
        if (json_integer_value(json_array_get(part, 1)) != l->n)
            latest_free(l);
    }
    return rc;
}

/* A file of a stored artifact is intact when it exists inside out_dir. */
static int file_ok(const proc_ctx *c, const char *path)
{
    size_t n = strlen(c->out_dir);
    return path && strncmp(path, c->out_dir, n) == 0 && path[n] == '/' && proc_file_size(path) >= 0;
}

/* 1 when the latest artifacts l of stage st stand for input hash hex. */
static int unchanged(proc_ctx *c, const proc_stage *st, const proc_latest *l, const char *hex,
                     gn_err *e, int *rc)
{
    *rc = 0;
    if (!l->rows || l->n == 0)
        return 0;
    size_t k;
    json_t *row;
    json_array_foreach(l->rows, k, row)
    {
        json_t *m = json_object_get(row, "metrics");
        const char *h = json_string_value(json_object_get(m, "input_hash"));
        if (!h || strcmp(h, hex) != 0)
            return 0;
        const char *path = json_string_value(json_object_get(row, "path"));
        if (path && !file_ok(c, path))
            return 0;
        size_t j;
        json_t *f;
        json_array_foreach(json_object_get(m, "files"), j, f)
        {
            if (!file_ok(c, json_string_value(json_object_get(f, "path"))))
                return 0;
        }
    }
    if (st->output_hash) {
        uint64_t oh;
        if ((*rc = st->output_hash(c, &oh, e)))
            return 0;
        char ohex[17];
        gn_hash_hex(oh, ohex);
        const char *want = json_string_value(
            json_object_get(json_object_get(json_array_get(l->rows, 0), "metrics"), "output_hash"));
        if (!want || strcmp(want, ohex) != 0)
            return 0;
    }
    return 1;
}

static long peak_rss_kb(void)
{
    struct rusage ru;
    return getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_maxrss : -1;
}

static double now_s(void)
{
    return gn_store_monotonic();
}

/* Write the rows of one execution in one transaction. */
static int store_rows(proc_ctx *c, const proc_stage *st, proc_rows *rows, const char *hex,
                      double wall, long rss, gn_err *e)
{
    char ohex[17] = "";
    int rc = 0;
    if (st->output_hash) {
        uint64_t oh;
        if ((rc = st->output_hash(c, &oh, e)))
            return rc;
        gn_hash_hex(oh, ohex);
    }
    char created[32];
    gn_store_now_iso(created, sizeof created);
    if ((rc = gn_store_begin(c->s, e)))
        return rc;
    for (int k = 0; k < rows->n && !rc; k++) {
        proc_row *r = &rows->v[k];
        json_object_set_new(r->metrics, "input_hash", json_string(hex));
        json_object_set_new(r->metrics, "part", json_pack("[i,i]", k, rows->n));
        if (k == 0 && ohex[0])
            json_object_set_new(r->metrics, "output_hash", json_string(ohex));
        char *mt = json_dumps(r->metrics, JSON_COMPACT | JSON_REAL_PRECISION(17));
        if (!mt) {
            rc = gn_err_set(e, GN_ENOMEM, "run %lld: cannot encode the %s metrics",
                            (long long)c->run, st->name);
            break;
        }
        gn_artifact_new a = {.run = c->run,
                             .stage = st->name,
                             .kind = r->kind,
                             .created = created,
                             .path = r->path,
                             .content = r->content,
                             .content_len = r->content_len,
                             .metrics = mt,
                             .wall_s = wall,
                             .peak_rss_kb = rss};
        rc = gn_store_artifact_add(c->s, &a, NULL, e);
        free(mt);
    }
    if (!rc)
        rc = gn_store_commit(c->s, e);
    if (rc)
        gn_store_rollback(c->s);
    return rc;
}

static void rows_free(proc_rows *rows)
{
    for (int k = 0; k < rows->n; k++) {
        free(rows->v[k].path);
        free(rows->v[k].content);
        json_decref(rows->v[k].metrics);
    }
    rows->n = 0;
}

static void report_stage(gn_stage_report *sr, const proc_stage *st, const proc_latest *l)
{
    sr->first_artifact = l->first;
    sr->last_artifact = l->last;
    sr->nartifacts = l->n;
    sr->wall_s = l->wall_s;
    sr->peak_rss_kb = l->peak_rss_kb;
    json_t *ms = json_array();
    size_t k;
    json_t *row;
    json_array_foreach(l->rows, k, row)
    {
        json_array_append(ms, json_object_get(row, "metrics"));
    }
    st->figure(ms, sr->figure, sizeof sr->figure);
    sr->metrics = json_dumps(ms, JSON_COMPACT | JSON_REAL_PRECISION(17));
    json_decref(ms);
}

/* Name the failing stage in front of its message ("fit: ..."). */
static int stage_failed(const char *name, int rc, gn_err *e)
{
    if (e && e->code && strncmp(e->msg, name, strlen(name)) != 0) {
        char msg[GN_ERR_MSG_MAX];
        snprintf(msg, sizeof msg, "%s", e->msg);
        snprintf(e->msg, sizeof e->msg, "%s: %.*s", name, (int)(sizeof e->msg - strlen(name) - 3),
                 msg);
    }
    return rc;
}

/* 1 (with the reason in note) when the scene needs no output of this stage: the
 * interpolant and its tensor tree serve only renderers that take the tree XML. */
static int scene_skips(const proc_ctx *c, const char *stage, char *note, size_t n)
{
    if (!c->scene || (c->scene->renderers & (1u << GN_EXPORT_RADIANCE)))
        return 0;
    if (strcmp(stage, "interp") != 0 && strcmp(stage, "ttree") != 0)
        return 0;
    snprintf(note, n,
             "not needed: the scene has no renderer that takes the tensor-tree XML "
             "(radiance)");
    return 1;
}

/* With a scene: the run must have measured every component it asks for, before any work. */
static int scene_check(proc_ctx *c, gn_err *e)
{
    unsigned measured = 0;
    int rc = proc_measured_parts(c, &measured, e);
    if (!rc)
        rc = gn_scene_check(c->scene, measured, c->run, e);
    return rc;
}

/* One stage: hash, skip or run, store, and load what it left. */
static int do_stage(proc_ctx *c, const proc_stage *st, int force, gn_stage_report *sr,
                    int64_t *added, gn_err *e)
{
    sr->name = st->name;
    c->stage = st->name;
    double t0 = now_s();
    if (c->progress)
        c->progress(c->progress_ctx, 0, st->name, NULL, 0, GN_STAGE_RAN, 0);
    uint64_t h = 0;
    int rc = scene_skips(c, st->name, sr->note, sizeof sr->note)
                 ? GN_STAGE_NOT_NEEDED
                 : st->input_hash(c, &h, sr->note, sizeof sr->note, e);
    if (rc == GN_STAGE_NOT_NEEDED) {
        sr->status = GN_STAGE_NOT_NEEDED;
        snprintf(sr->figure, sizeof sr->figure, "%s", sr->note);
        if (c->progress)
            c->progress(c->progress_ctx, 1, st->name, NULL, 1, sr->status, now_s() - t0);
        return 0;
    }
    if (rc)
        return rc;
    gn_hash_hex(h, sr->input_hash);
    proc_latest *l = &c->done[c->ndone];
    if ((rc = load_latest(c, st->name, l, e)))
        return rc;
    int same = !force && unchanged(c, st, l, sr->input_hash, e, &rc);
    if (rc)
        return rc;
    if (same) {
        sr->status = GN_STAGE_UNCHANGED;
    } else {
        latest_free(l);
        proc_rows rows = {.n = 0};
        double t1 = now_s();
        rc = st->run(c, &rows, e);
        double wall = now_s() - t1;
        if (!rc)
            rc = store_rows(c, st, &rows, sr->input_hash, wall, peak_rss_kb(), e);
        if (!rc)
            *added += rows.n;
        rows_free(&rows);
        if (!rc)
            rc = load_latest(c, st->name, l, e);
        if (rc)
            return rc;
        sr->status = GN_STAGE_RAN;
    }
    c->done_name[c->ndone++] = st->name;
    report_stage(sr, st, l);
    if (c->progress)
        c->progress(c->progress_ctx, 1, st->name, NULL, 1, sr->status, now_s() - t0);
    return 0;
}

/* The absolute form of path without touching the file system: its real path when it
 * exists, else the current directory joined with it. */
static int abs_path(const char *path, char out[4096], gn_err *e)
{
    if (realpath(path, out))
        return 0;
    char cwd[4096];
    if (path[0] == '/')
        cwd[0] = 0;
    else if (!getcwd(cwd, sizeof cwd))
        return gn_err_set(e, GN_EIO, "%s: cannot find the current directory: %s", path,
                          strerror(errno));
    if (snprintf(out, 4096, "%s%s%s", cwd, cwd[0] ? "/" : "", path) >= 4096)
        return gn_err_set(e, GN_EINVAL, "%s: path too long", path);
    return 0;
}

int gn_process(const char *db, int64_t run, const gn_process_opts *o, gn_process_report *r,
               gn_err *e)
{
    memset(r, 0, sizeof *r);
    r->run = run;
    proc_ctx c;
    memset(&c, 0, sizeof c);
    c.db = db;
    c.run = run;
    c.exports = o->exports ? o->exports : GN_PROCESS_EXPORT_ALL;
    c.scene = o->scene;
    c.components = 0xFu;
    c.budget = o->tree_budget > 0 ? o->tree_budget : 0.05;
    c.tree_max_bytes = o->tree_max_bytes;
    if (c.scene) {
        c.tree_max_bytes = c.scene->max_tree_bytes;
        c.exports = c.scene->renderers;
        c.components = c.scene->components;
        c.budget = c.scene->error_budget;
    }
    c.progress = o->progress;
    c.progress_ctx = o->progress_ctx;
    if (!o->out_dir || !o->out_dir[0])
        return gn_err_set(e, GN_EINVAL, "process: no output directory");
    struct stat dbst;
    if (stat(db, &dbst) != 0) /* never create a database here */
        return gn_err_set(e, GN_ENOTFOUND, "%s: no such session database", db);
    int rc = gn_store_open(&c.s, db, GN_STORE_RW, e);
    if (!rc)
        rc = gn_store_run_get(c.s, run, &c.ri, e);
    if (!rc)
        rc = gn_store_index(c.s, e);
    if (!rc)
        rc = abs_path(o->out_dir, r->out_dir, e);
    c.out_dir = r->out_dir;
    if (!rc && c.scene)
        rc = scene_check(&c, e);
    for (int k = 0; k < NSTAGES && !rc; k++) {
        rc = do_stage(&c, &stages[k], o->force, &r->stage[k], &r->artifacts_added, e);
        if (rc)
            stage_failed(stages[k].name, rc, e);
        r->nstages = k + 1;
    }
    if (!rc && c.scene)
        rc = proc_scene_prune(&c, r->stage, r->nstages, &r->artifacts_removed, e);
    const proc_latest *fit = proc_done(&c, "fit");
    if (fit && fit->content)
        r->fit_json = strdup(fit->content);
    for (int k = 0; k < c.ndone; k++)
        latest_free(&c.done[k]);
    if (c.ndone < GN_PROCESS_MAX_STAGES)
        latest_free(&c.done[c.ndone]);
    gn_store_close(c.s);
    return rc;
}

void gn_process_report_free(gn_process_report *r)
{
    for (int k = 0; k < r->nstages; k++)
        free(r->stage[k].metrics);
    free(r->fit_json);
    memset(r, 0, sizeof *r);
}
