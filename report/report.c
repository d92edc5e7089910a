/* report.c — gn_report: make the run's artifacts exist (the stage runner, skipping what is
 * unchanged), load what the sections draw from (the run's samples with the stages' 10 %
 * held-out split, the three representations behind gn_repr), then write the sections in
 * priority order into index.html and report.md (page.c). */
#include "internal.h"

#include <errno.h>
#include <fontconfig/fontconfig.h>
#include <jansson.h>
#include <libgen.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

const char *const rp_repr_name[3] = {"Walter fit", "interpolant", "tensor tree"};

void rp_progress(rp_ctx *c, const char *step, double frac_of_step)
{
    if (c->o->progress)
        c->o->progress(c->o->progress_ctx, step, c->step_base + c->step_span * frac_of_step);
}

void rp_slice_open(rp_slice *s, const gn_bsdf_src *src, const double i[3])
{
    s->src = src;
    s->i[0] = i[0], s->i[1] = i[1], s->i[2] = i[2];
    s->sl = src->slice_new ? src->slice_new(src->ctx, i) : NULL;
}

double rp_slice_eval(void *p, const double o[3])
{
    rp_slice *s = p;
    return s->sl ? s->src->slice_eval(s->sl, o) : s->src->eval(s->src->ctx, s->i, o);
}

void rp_slice_close(rp_slice *s)
{
    if (s->sl)
        s->src->slice_free(s->sl);
    s->sl = NULL;
}

int rp_incidents(const rp_ctx *c, int max, double *theta, double *phi)
{
    double th[256], ph[256];
    int n = 0;
    for (size_t g = 0; g < c->d.ngroups && n < 256; g++) {
        const gn_fit_group *G = &c->d.groups[g];
        int dup = 0;
        for (int k = 0; k < n && !dup; k++)
            dup = fabs(th[k] - G->theta_i) < 1e-6 && fabs(ph[k] - G->phi_i) < 1e-6;
        if (!dup)
            th[n] = G->theta_i, ph[n++] = G->phi_i;
    }
    for (int a = 1; a < n; a++) /* insertion sort by θi, then φi */
        for (int b = a; b > 0 && (th[b] < th[b - 1] || (th[b] == th[b - 1] && ph[b] < ph[b - 1]));
             b--) {
            double t = th[b];
            th[b] = th[b - 1], th[b - 1] = t;
            t = ph[b];
            ph[b] = ph[b - 1], ph[b - 1] = t;
        }
    if (max <= 0 || max >= n) {
        for (int k = 0; k < n; k++)
            theta[k] = th[k], phi[k] = ph[k];
        return n;
    }
    for (int k = 0; k < max; k++) {
        int j = max == 1 ? 0 : (int)lround((double)k * (n - 1) / (max - 1));
        theta[k] = th[j], phi[k] = ph[j];
    }
    return max;
}

static void step(rp_ctx *c, double base, double span)
{
    c->step_base = base;
    c->step_span = span;
}

static int mkdir_p(const char *path, gn_err *e)
{
    char buf[4096];
    if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf)
        return gn_err_set(e, GN_EINVAL, "%s: path too long", path);
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = 0;
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            return gn_err_set(e, GN_EIO, "%s: cannot create: %s", buf, strerror(errno));
        *p = '/';
    }
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        return gn_err_set(e, GN_EIO, "%s: cannot create: %s", buf, strerror(errno));
    return 0;
}

typedef struct fit_dir {
    char dir[4096];
} fit_dir;

static int on_fit(void *ctx, const gn_artifact_info *ai)
{
    fit_dir *f = ctx;
    if (ai->path && strcmp(ai->kind, "fit-json") == 0) {
        char tmp[4096];
        snprintf(tmp, sizeof tmp, "%s", ai->path);
        snprintf(f->dir, sizeof f->dir, "%s", dirname(tmp));
    }
    return 0;
}

/* Where `gonio process` keeps this run's files: the latest fit artifact's directory. */
static int artifacts_dir(const char *db, int64_t run, char *out, size_t n, gn_err *e)
{
    gn_store *s = NULL;
    fit_dir f = {{0}};
    int rc = gn_store_open(&s, db, GN_STORE_RDONLY, e);
    if (!rc)
        rc = gn_store_artifacts(s, run, "fit", on_fit, &f, e);
    gn_store_close(s);
    if (rc)
        return rc;
    if (f.dir[0])
        snprintf(out, n, "%s", f.dir);
    else
        snprintf(out, n, "gonio-run-%lld", (long long)run);
    return 0;
}

typedef struct fwd {
    rp_ctx *c;
} fwd;

static void on_stage(void *ctx, int event, const char *stage, const char *sub, double frac,
                     gn_stage_status status, double seconds)
{
    (void)status, (void)seconds, (void)sub;
    rp_ctx *c = ctx;
    char b[64];
    snprintf(b, sizeof b, "process: %s", stage);
    if (event == 0)
        c->stages_started++;
    double f = event == 2 ? frac : event == 1 ? 1 : 0;
    int k = c->stages_started > 0 ? c->stages_started - 1 : 0;
    rp_progress(c, b, fmin(1, (k + f) / 5.0)); /* the runner has 5 stages today */
}

/* The file the first artifact row of a stage names (metrics.files[0].path). */
static int stage_file(rp_ctx *c, const char *name, char *out, size_t n)
{
    for (int k = 0; k < c->pr.nstages; k++) {
        const gn_stage_report *s = &c->pr.stage[k];
        if (strcmp(s->name, name) != 0 || !s->metrics)
            continue;
        json_error_t je;
        json_t *m = json_loads(s->metrics, 0, &je);
        const char *p = json_string_value(json_object_get(
            json_array_get(json_object_get(json_array_get(m, 0), "files"), 0), "path"));
        if (p)
            snprintf(out, n, "%s", p);
        json_decref(m);
        return p ? 0 : -1;
    }
    return -1;
}

static int load(rp_ctx *c, gn_err *e)
{
    gn_fit_data_init(&c->d);
    int rc = gn_fit_data_load_store_flags(&c->d, c->db, c->run, GN_FIT_SKIP_FLAGS, e);
    if (!rc)
        rc = gn_fit_data_weights(&c->d, 8, e);
    if (rc)
        return rc;
    gn_fit_data_hold_out(&c->d, 0.1, 1);
    for (size_t g = 0; g < c->d.ngroups; g++)
        if (c->d.groups[g].hemisphere == 't')
            c->has_t = 1;
    static const char *const st[3] = {"fit", "interp", "ttree"};
    for (int k = 0; k < 3; k++) {
        if (stage_file(c, st[k], c->path[k], sizeof c->path[k]))
            continue;
        if ((rc = gn_repr_open(c->path[k], &c->rep[k], e)))
            return rc;
        c->have[k] = 1;
        gn_repr_src(&c->rep[k], 0, &c->src[k]);
    }
    if (!c->have[0])
        return gn_err_set(e, GN_ENOTFOUND, "run %lld: no Walter fit artifact", (long long)c->run);
    return 0;
}

int gn_report(const char *db, int64_t run, const gn_report_opts *o, gn_report_result *r,
              gn_err *e)
{
    memset(r, 0, sizeof *r);
    r->run = run;
    double t0 = gn_store_monotonic();
    char times[512] = "";
    rp_ctx c;
    memset(&c, 0, sizeof c);
    c.db = db;
    c.run = run;
    c.o = o;
    c.r = r;
    struct stat st;
    if (stat(db, &st) != 0)
        return gn_err_set(e, GN_ENOTFOUND, "%s: no such session database", db);
    if (!o->out_dir || !o->out_dir[0])
        return gn_err_set(e, GN_EINVAL, "report: no output directory");
    int rc = mkdir_p(o->out_dir, e);
    if (!rc && !realpath(o->out_dir, r->out_dir))
        rc = gn_err_set(e, GN_EIO, "%s: %s", o->out_dir, strerror(errno));
    if (!rc) {
        if (o->artifacts_dir)
            snprintf(r->artifacts_dir, sizeof r->artifacts_dir, "%s", o->artifacts_dir);
        else
            rc = artifacts_dir(db, run, r->artifacts_dir, sizeof r->artifacts_dir, e);
    }
    if (!rc) {
        step(&c, 0, 0.3);
        gn_process_opts po = {.out_dir = r->artifacts_dir, .scene = o->scene,
                              .progress = on_stage, .progress_ctx = &c};
        rc = gn_process(db, run, &po, &c.pr, e);
        if (!rc)
            snprintf(r->artifacts_dir, sizeof r->artifacts_dir, "%s", c.pr.out_dir);
    }
    if (!rc)
        rc = load(&c, e);
    if (!rc)
        rc = rp_page_open(&c, e);
    if (!rc) {
        char t[128];
        snprintf(t, sizeof t, "gonio report: run %lld", (long long)run);
        rp_heading(&c, 1, t);
        rp_para(&c, "Session database %s; artifacts in %s.", db, r->artifacts_dir);
        step(&c, 0.3, 0.02);
        rc = rp_table1(&c, e);
    }
    /* the sections after the table, with their shares of the progress bar */
    static const struct {
        const char *name;
        int (*fn)(rp_ctx *, gn_err *);
        double base, span;
    } sec[] = {{"hemispheres", rp_incident, 0.32, 0.2},
               {"R and T", rp_albedo, 0.52, 0.1},
               {"error vs time", rp_tradeoff, 0.62, 0.16},
               {"acquisition", rp_acq, 0.78, 0.12},
               {"render", rp_render, 0.90, 0.10}};
    double tp = gn_store_monotonic();
    snprintf(times, sizeof times, "stages and loading %.2f s", tp - t0);
    for (size_t k = 0; k < sizeof sec / sizeof sec[0] && !rc; k++) {
        step(&c, sec[k].base, sec[k].span);
        rc = sec[k].fn(&c, e);
        double tn = gn_store_monotonic();
        size_t len = strlen(times);
        snprintf(times + len, sizeof times - len, ", %s %.2f s", sec[k].name, tn - tp);
        tp = tn;
    }
    if (c.md || c.html) {
        if (!rc) {
            rp_para(&c, "Report written in %.1f s (%s).", gn_store_monotonic() - t0, times);
        }
        int rc2 = rp_page_close(&c, e);
        if (!rc)
            rc = rc2;
    }
    free(c.html);
    for (int k = 0; k < 3; k++)
        if (c.have[k])
            gn_repr_close(&c.rep[k]);
    gn_fit_data_free(&c.d);
    gn_process_report_free(&c.pr);
    r->seconds = gn_store_monotonic() - t0;
    snprintf(r->timing, sizeof r->timing, "%s", times);
    if (o->progress && !rc)
        o->progress(o->progress_ctx, "done", 1);
    return rc;
}

void gn_report_release_caches(void)
{
    cairo_debug_reset_static_data();
    FcFini();
}
