/* test_report.c — `gonio report RUN --db DB --out DIR` through the real binary on a small
 * synthetic goniod capture (walter-iso-like, θi 30° and 60°, both hemispheres) that has not
 * been processed: the report runs the stages itself, then writes index.html, report.md,
 * report.json and its PNGs. Checked independently of the report code: every PNG decodes
 * with cairo, has a non-trivial size and more than one colour; index.html embeds each PNG
 * as a data: URI whose bytes (decoded here by a hand-written base64 decoder) are exactly
 * the file's, and has no http(s) reference; report.md links each PNG; the table's numbers
 * equal the artifact rows read with SQLite (metrics, wall_s), the artifact files' sizes
 * (stat) and the database's size; a second report runs no stage again. */
#include "check.h"
#include "cli_run.h"
#include "capture.h"

#include <cairo.h>
#include <jansson.h>
#include <math.h>
#include <sqlite3.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

static cli_result r;

static char *slurp_all(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)len + 1);
    size_t got = fread(b, 1, (size_t)len, f);
    fclose(f);
    b[got] = 0;
    if (n)
        *n = got;
    return b;
}

static long long fsize(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 ? (long long)st.st_size : -1;
}

/* The latest artifact row of a stage: metrics (parsed), wall_s. */
static json_t *artifact(const char *db, long long run, const char *stage, double *wall)
{
    sqlite3 *h = NULL;
    json_t *m = NULL;
    if (sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK) {
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(h,
                               "SELECT metrics, wall_s FROM artifact WHERE run_id = ? AND stage = ? "
                               "ORDER BY id DESC LIMIT 1",
                               -1, &st, NULL) == SQLITE_OK) {
            sqlite3_bind_int64(st, 1, run);
            sqlite3_bind_text(st, 2, stage, -1, SQLITE_STATIC);
            if (sqlite3_step(st) == SQLITE_ROW) {
                json_error_t je;
                m = json_loads((const char *)sqlite3_column_text(st, 0), 0, &je);
                *wall = sqlite3_column_double(st, 1);
            }
        }
        sqlite3_finalize(st);
    }
    sqlite3_close(h);
    return m;
}

static long long artifact_count(const char *db)
{
    sqlite3 *h = NULL;
    long long n = -1;
    if (sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK) {
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(h, "SELECT count(*) FROM artifact", -1, &st, NULL) == SQLITE_OK &&
            sqlite3_step(st) == SQLITE_ROW)
            n = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
    }
    sqlite3_close(h);
    return n;
}

static int b64val(int ch)
{
    if (ch >= 'A' && ch <= 'Z')
        return ch - 'A';
    if (ch >= 'a' && ch <= 'z')
        return ch - 'a' + 26;
    if (ch >= '0' && ch <= '9')
        return ch - '0' + 52;
    if (ch == '+')
        return 62;
    if (ch == '/')
        return 63;
    return -1;
}

/* Decode base64 from s up to the first character outside the alphabet (padding ends it). */
static unsigned char *unb64(const char *s, size_t *n)
{
    size_t len = 0;
    while (b64val(s[len]) >= 0 || s[len] == '=')
        len++;
    unsigned char *out = malloc(len);
    size_t k = 0;
    unsigned acc = 0;
    int bits = 0;
    for (size_t j = 0; j < len && s[j] != '='; j++) {
        acc = acc << 6 | (unsigned)b64val(s[j]);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out[k++] = (unsigned char)(acc >> bits & 0xff);
        }
    }
    *n = k;
    return out;
}

/* A PNG that decodes, is at least 200 × 150 and has more than one colour. */
static void check_png(const char *path)
{
    cairo_surface_t *s = cairo_image_surface_create_from_png(path);
    CHECK(cairo_surface_status(s) == CAIRO_STATUS_SUCCESS);
    if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
        int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
        int stride = cairo_image_surface_get_stride(s);
        CHECK(w >= 200 && h >= 150);
        const unsigned char *d = cairo_image_surface_get_data(s);
        uint32_t first = *(const uint32_t *)d & 0xffffff;
        long other = 0;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++)
                other += (*(const uint32_t *)(d + (size_t)y * stride + 4 * (size_t)x) & 0xffffff) != first;
        if (other < w * h / 100)
            fprintf(stderr, "%s: nearly flat (%ld pixels differ)\n", path, other);
        CHECK(other >= w * h / 100);
    }
    cairo_surface_destroy(s);
}

static json_t *row_of(json_t *out, const char *name)
{
    size_t k;
    json_t *w;
    json_array_foreach(json_object_get(out, "table"), k, w)
    {
        if (strcmp(json_string_value(json_object_get(w, "name")), name) == 0)
            return w;
    }
    return NULL;
}

static double jnum_of(json_t *o, const char *k)
{
    json_t *v = json_object_get(o, k);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

/* The "held_out_samples" figure of one side of a stage's held_out object. */
static double side(json_t *m, const char *s, const char *k)
{
    return jnum_of(json_object_get(json_object_get(json_object_get(m, "held_out"), s),
                              "held_out_samples"),
              k);
}

static const char *file0(json_t *m)
{
    return json_string_value(
        json_object_get(json_array_get(json_object_get(m, "files"), 0), "path"));
}

/* report.md shows v as %.4g */
static void md_has(const char *md, double v)
{
    char b[64];
    snprintf(b, sizeof b, "%.4g", v);
    if (!strstr(md, b))
        fprintf(stderr, "report.md lacks %s\n", b);
    CHECK(strstr(md, b) != NULL);
}

int main(void)
{
    const char *tmp = GN_BINARY_DIR "/test_report.d";
    mkdir(tmp, 0777);
    CHECK(chdir(tmp) == 0);
    char db[512], out[600], path[1400];
    snprintf(db, sizeof db, "%s/cap.db", tmp);
    snprintf(out, sizeof out, "%s/report", tmp);
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &cap_walter_params, &e) == 0);
    static const double ti[] = {30, 60};
    cap_spec sp;
    cap_defaults(&sp);
    sp.model = &m;
    sp.n_inc = 2;
    sp.theta_i = ti;
    sp.dtheta = 3;
    sp.dphi = 6;
    sp.ref_every = 10;
    sp.dark_every = 15;
    cap_out co;
    CHECK(cap_build(db, &sp, &co) == 0);
    long long run = co.run;

    /* 1. the report of an unprocessed run: it runs the stages itself */
    cli_run(&r, tmp, "report %lld --db %s --out %s --artifacts %s/art --quick --json", run, db,
            out, tmp);
    if (r.status != 0)
        fprintf(stderr, "gonio report: exit %d: %s\n", r.status, r.err);
    CHECK(r.status == 0);
    json_error_t je;
    json_t *o = json_loads(r.out, 0, &je);
    CHECK(o != NULL);

    /* files */
    snprintf(path, sizeof path, "%s/index.html", out);
    size_t hlen = 0;
    char *html = slurp_all(path, &hlen);
    CHECK(html != NULL);
    snprintf(path, sizeof path, "%s/report.md", out);
    char *md = slurp_all(path, NULL);
    CHECK(md != NULL);
    snprintf(path, sizeof path, "%s/report.json", out);
    CHECK(fsize(path) > 0);
    if (!html || !md || !o) {
        free(html);
        free(md);
        json_decref(o);
        return check_done("test_report");
    }

    /* every PNG decodes, is embedded byte for byte, and is linked from the markdown */
    json_t *imgs = json_object_get(o, "images");
    CHECK(json_array_size(imgs) >= 6);
    size_t k;
    json_t *im;
    const char *cur = html;
    json_array_foreach(imgs, k, im)
    {
        const char *name = json_string_value(im);
        snprintf(path, sizeof path, "%s/%s", out, name);
        check_png(path);
        size_t plen = 0;
        char *png = slurp_all(path, &plen);
        CHECK(png != NULL && plen > 1000);
        /* images appear in the HTML in the order they were made */
        const char *u = strstr(cur, "src=\"data:image/png;base64,");
        CHECK(u != NULL);
        if (u && png) {
            size_t dn = 0;
            unsigned char *dec = unb64(u + strlen("src=\"data:image/png;base64,"), &dn);
            CHECK(dn == plen && memcmp(dec, png, plen) == 0);
            free(dec);
            cur = u + 1;
        }
        char link[200];
        snprintf(link, sizeof link, "](%s)", name);
        CHECK(strstr(md, link) != NULL);
        free(png);
    }
    CHECK(strstr(html, "http://") == NULL);
    CHECK(strstr(html, "https://") == NULL);
    CHECK(strstr(html, "<script") == NULL);
    CHECK(strstr(html, "<link") == NULL);

    /* the table against the artifact rows and files */
    double wf = 0, wi = 0, wt = 0;
    json_t *fm = artifact(db, run, "fit", &wf);
    json_t *imt = artifact(db, run, "interp", &wi);
    json_t *tm = artifact(db, run, "ttree", &wt);
    CHECK(fm && imt && tm);
    json_t *w = row_of(o, "measured data");
    char wal[600];
    snprintf(wal, sizeof wal, "%s-wal", db);
    CHECK(w && jnum_of(w, "bytes") == (double)(fsize(db) + (fsize(wal) > 0 ? fsize(wal) : 0)));
    snprintf(path, sizeof path, "%lld samples", (long long)json_integer_value(json_object_get(fm, "samples")));
    CHECK(w && strstr(json_string_value(json_object_get(w, "what")), path) != NULL);
    CHECK(strstr(md, path) != NULL);

    w = row_of(o, "Walter parameters");
    CHECK(w != NULL);
    CHECK(jnum_of(w, "bytes") == (double)fsize(file0(fm)));
    CHECK(jnum_of(w, "seconds") == wf);
    json_t *h = json_object_get(fm, "held_out");
    CHECK(jnum_of(w, "rel_rms") == jnum_of(h, "rel_rms"));
    CHECK(jnum_of(w, "log_rms") == jnum_of(h, "log_rms"));
    md_has(md, jnum_of(h, "rel_rms"));
    md_has(md, jnum_of(h, "log_rms"));
    snprintf(path, sizeof path, "%lld", fsize(file0(fm)));
    CHECK(strstr(md, path) != NULL);

    static const char *const rows[2] = {"interpolant", "tensor tree XML"};
    json_t *ms[2] = {imt, tm};
    double walls[2] = {wi, wt};
    for (int j = 0; j < 2; j++) {
        w = row_of(o, rows[j]);
        CHECK(w != NULL);
        CHECK(jnum_of(w, "bytes") == (double)fsize(file0(ms[j])));
        CHECK(jnum_of(w, "seconds") == walls[j]);
        CHECK(jnum_of(w, "rel_rms_r") == side(ms[j], "reflection", "rel_rms"));
        CHECK(jnum_of(w, "log_rms_r") == side(ms[j], "reflection", "log_rms"));
        CHECK(jnum_of(w, "rel_rms_t") == side(ms[j], "transmission", "rel_rms"));
        CHECK(jnum_of(w, "log_rms_t") == side(ms[j], "transmission", "log_rms"));
        CHECK(isfinite(jnum_of(w, "rel_rms_t")));
        md_has(md, side(ms[j], "reflection", "rel_rms"));
        md_has(md, side(ms[j], "transmission", "log_rms"));
        char b[64];
        snprintf(b, sizeof b, "%.3f", walls[j]);
        CHECK(strstr(md, b) != NULL);
    }
    CHECK(jnum_of(row_of(o, "tensor tree XML"), "bytes") == (double)json_integer_value(json_object_get(tm, "bytes")));

    /* 2. a second report finds every stage unchanged: no artifact row added */
    long long na = artifact_count(db);
    cli_run(&r, tmp, "report %lld --db %s --out %s --artifacts %s/art --quick", run, db, out, tmp);
    CHECK(r.status == 0);
    CHECK(artifact_count(db) == na);
    CHECK(strstr(r.out, "index.html") != NULL);

    /* 3. usage errors and failures */
    cli_run(&r, tmp, "report %lld --db %s", run, db);
    CHECK(r.status == 2);
    cli_run(&r, tmp, "report 999 --db %s --out %s/x", db, tmp);
    CHECK(r.status == 1);
    CHECK(strchr(r.err, '\n') == strrchr(r.err, '\n'));

    json_decref(fm);
    json_decref(imt);
    json_decref(tm);
    json_decref(o);
    free(html);
    free(md);
    return check_done("test_report");
}
