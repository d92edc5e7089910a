/* table.c — the Table-1-like table of a report: for the measured data, the Walter fit,
 * the interpolant and the tensor tree, their storage, run time and held-out error, every
 * number read from the stage reports of the run's artifacts (post.h gn_stage_report:
 * wall_s and the rows' metrics), the database size from the file system. Also writes
 * DIR/report.json with the same numbers. */
#include "internal.h"

#include <jansson.h>
#include <math.h>
#include <string.h>
#include <sys/stat.h>

static const gn_stage_report *stage(const rp_ctx *c, const char *name)
{
    for (int k = 0; k < c->pr.nstages; k++)
        if (strcmp(c->pr.stage[k].name, name) == 0 && c->pr.stage[k].metrics)
            return &c->pr.stage[k];
    return NULL;
}

static double num(json_t *v)
{
    return json_is_number(v) ? json_number_value(v) : NAN;
}

static void side(json_t *held, const char *s, double *rel, double *lg)
{
    json_t *h = json_object_get(json_object_get(held, s), "held_out_samples");
    *rel = num(json_object_get(h, "rel_rms"));
    *lg = num(json_object_get(h, "log_rms"));
}

static void row_init(gn_report_row *w, const char *name)
{
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "%s", name);
    w->bytes = -1;
    w->seconds = w->rel_rms_r = w->log_rms_r = w->rel_rms_t = w->log_rms_t = w->rel_rms =
        w->log_rms = NAN;
}

static long long fsize(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 ? (long long)st.st_size : 0;
}

/* The rows from the stage reports. */
static void collect(rp_ctx *c)
{
    gn_report_result *r = c->r;
    json_error_t je;
    const gn_stage_report *fit = stage(c, "fit"), *ip = stage(c, "interp"),
                          *tt = stage(c, "ttree");
    json_t *fa = fit ? json_loads(fit->metrics, 0, &je) : NULL;
    json_t *ia = ip ? json_loads(ip->metrics, 0, &je) : NULL;
    json_t *ta = tt ? json_loads(tt->metrics, 0, &je) : NULL;
    json_t *fm = json_array_get(fa, 0), *im = json_array_get(ia, 0), *tm = json_array_get(ta, 0);
    gn_report_row *w = &r->row[0];
    row_init(w, "measured data");
    char wal[4200];
    snprintf(wal, sizeof wal, "%s-wal", c->db);
    w->bytes = fsize(c->db) + fsize(wal);
    snprintf(w->what, sizeof w->what, "%lld samples, %zu incident groups",
             (long long)json_integer_value(json_object_get(fm, "samples")), c->d.ngroups);

    w = &r->row[1];
    row_init(w, "Walter parameters");
    if (fm) {
        w->bytes = json_integer_value(
            json_object_get(json_array_get(json_object_get(fm, "files"), 0), "bytes"));
        w->seconds = fit->wall_s;
        json_t *h = json_object_get(fm, "held_out");
        w->rel_rms = num(json_object_get(h, "rel_rms"));
        w->log_rms = num(json_object_get(h, "log_rms"));
        snprintf(w->what, sizeof w->what, "%s, %s", json_string_value(json_object_get(fm, "model")),
                 json_string_value(json_object_get(fm, "variant")));
    }
    w = &r->row[2];
    row_init(w, "interpolant");
    if (im) {
        w->bytes = json_integer_value(
            json_object_get(json_array_get(json_object_get(im, "files"), 0), "bytes"));
        w->seconds = ip->wall_s;
        json_t *h = json_object_get(im, "held_out");
        side(h, "reflection", &w->rel_rms_r, &w->log_rms_r);
        side(h, "transmission", &w->rel_rms_t, &w->log_rms_t);
        snprintf(w->what, sizeof w->what, "WKB14, %lld lobes",
                 (long long)json_integer_value(json_object_get(im, "lobes")));
    }
    w = &r->row[3];
    row_init(w, "tensor tree XML");
    if (tm) {
        w->bytes = json_integer_value(json_object_get(tm, "bytes"));
        w->seconds = tt->wall_s;
        json_t *h = json_object_get(tm, "held_out");
        side(h, "reflection", &w->rel_rms_r, &w->log_rms_r);
        side(h, "transmission", &w->rel_rms_t, &w->log_rms_t);
        snprintf(w->what, sizeof w->what, "%s", json_string_value(json_object_get(tm, "kind")));
    }
    r->nrows = 4;
    json_decref(fa);
    json_decref(ia);
    json_decref(ta);
}

static void fmt(char *b, size_t n, double v)
{
    if (isfinite(v))
        snprintf(b, n, "%.4g", v);
    else
        snprintf(b, n, "–");
}

static void fmt2(char *b, size_t n, double r, double t, double all)
{
    char x[32], y[32];
    if (isfinite(all)) {
        snprintf(b, n, "%.4g (R+T)", all);
        return;
    }
    if (!isfinite(r) && !isfinite(t)) {
        snprintf(b, n, "–");
        return;
    }
    fmt(x, sizeof x, r);
    fmt(y, sizeof y, t);
    if (isfinite(t))
        snprintf(b, n, "R %s / T %s", x, y);
    else
        snprintf(b, n, "R %s", x);
}

static json_t *jnum(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static int write_json(rp_ctx *c, gn_err *e)
{
    json_t *rows = json_array();
    for (int k = 0; k < c->r->nrows; k++) {
        const gn_report_row *w = &c->r->row[k];
        json_array_append_new(
            rows, json_pack("{s:s,s:s,s:I,s:o,s:o,s:o,s:o,s:o,s:o,s:o}", "name", w->name, "what",
                            w->what, "bytes", (json_int_t)w->bytes, "seconds", jnum(w->seconds),
                            "rel_rms", jnum(w->rel_rms), "log_rms", jnum(w->log_rms),
                            "rel_rms_r", jnum(w->rel_rms_r), "log_rms_r", jnum(w->log_rms_r),
                            "rel_rms_t", jnum(w->rel_rms_t), "log_rms_t", jnum(w->log_rms_t)));
    }
    json_t *o = json_pack("{s:I,s:o}", "run", (json_int_t)c->run, "table", rows);
    char path[4200];
    snprintf(path, sizeof path, "%s/report.json", c->r->out_dir);
    int rc = json_dump_file(o, path, JSON_INDENT(1) | JSON_REAL_PRECISION(17));
    json_decref(o);
    return rc ? gn_err_set(e, GN_EIO, "%s: cannot write", path) : 0;
}

int rp_table1(rp_ctx *c, gn_err *e)
{
    collect(c);
    enum { NC = 6 };
    char cells[(GN_REPORT_ROWS + 1) * NC][128];
    const char *ptr[(GN_REPORT_ROWS + 1) * NC];
    static const char *const head[NC] = {"representation",     "content",
                                         "storage (bytes)",    "run time (s)",
                                         "held-out rel. RMS", "held-out log RMS"};
    for (int k = 0; k < NC; k++)
        snprintf(cells[k], sizeof cells[k], "%s", head[k]);
    for (int k = 0; k < c->r->nrows; k++) {
        const gn_report_row *w = &c->r->row[k];
        char(*cl)[128] = &cells[(k + 1) * NC];
        snprintf(cl[0], 128, "%s", w->name);
        snprintf(cl[1], 128, "%s", w->what);
        snprintf(cl[2], 128, "%lld", w->bytes);
        if (isfinite(w->seconds))
            snprintf(cl[3], 128, "%.3f", w->seconds);
        else
            snprintf(cl[3], 128, "–");
        fmt2(cl[4], 128, w->rel_rms_r, w->rel_rms_t, w->rel_rms);
        fmt2(cl[5], 128, w->log_rms_r, w->log_rms_t, w->log_rms);
    }
    for (int k = 0; k < (c->r->nrows + 1) * NC; k++)
        ptr[k] = cells[k];
    rp_heading(c, 2, "Storage, run time and held-out error (like Table 1 of Ward, Kurt & Bonneel 2014)");
    rp_table(c, NC, c->r->nrows, ptr);
    rp_para(c, "Storage: the session database file (raw and normalised streams, transcript), "
               "and each artifact file as `gonio process` wrote it. Run time: the wall time of "
               "the stage that made the artifact. Held-out errors on the 10 %% of samples left "
               "out of every model (seed 1): the Walter row gives the fit's own cos-weighted "
               "figures over both sides; the interpolant and tree rows "
               "rel. RMS = sqrt(sum (f^-f)^2 / sum f^2) and log RMS of ln((f^+0.001)/(f+0.001)) "
               "per side (R reflection, T transmission).");
    return write_json(c, e);
}
