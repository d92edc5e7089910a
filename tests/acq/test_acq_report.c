/* test_acq_report.c — the report's acquisition section (report/acq.c) on a small goniod run:
 * a glossy material (Walter, GGX reflection with alpha_r 0.03 on a small Lambert part)
 * measured here through gn_sim_measure at θi 20°, reflection only, tracks every 10° (θo 5,
 * 15, 25 …) and a peak patch (radius 4°, 0.25° steps) over the mirror direction; then
 * gn_report in quick mode with a scene that needs only the Walter fit (gltf). Checked:
 *  - two rows, the sparser first: fewer samples and a shorter duration;
 *  - the denser plan has no larger error than the sparser. Guaranteed by construction: the
 *    sparser plan (tracks every 20° — θo 10, 30, 50, 70 — and no peak patch) has no reading
 *    within 10° of θo of the mirror direction θo 20°, where this lobe has fallen to about
 *    1 % of its peak (GGX with alpha 0.03 at a half-angle of 5°), so its data hold no trace of
 *    the peak's height, while half of the evaluation pairs are drawn from the model and lie
 *    in the lobe; the denser one samples the lobe every 0.25°;
 *  - report.json's "acquisition" rows equal the markdown table's numbers (parsed from
 *    report.md) and gn_report_result's; transmission (not measured) is null / "–";
 *  - acq_time.png decodes with cairo and is embedded in index.html. */
#include "check.h"
#include "daemon.h"
#include "post.h"
#include "report.h"

#include <cairo.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char plan[] =
    "{\"sample\": {\"name\": \"acq_report\", \"symmetry\": \"isotropic\"},"
    " \"incident\": {\"list\": [[20, 0]]}, \"hemispheres\": [\"r\"],"
    " \"scan\": {\"track_step\": 10, \"along_step\": 2, \"peak\": true, \"peak_radius\": 4,"
    "  \"peak_step\": 0.25},"
    " \"detector\": {\"gain\": \"auto\", \"integration_s\": 0.001, \"rate_hz\": 200},"
    " \"dark\": {\"every_s\": 600, \"every_steps\": 8, \"reads\": 10},"
    " \"reference\": {\"every_s\": 600, \"every_steps\": 8}, \"lamp\": {\"warmup_s\": 0}}";

static const char scene[] = "{\"components\": [\"r_front\"], \"colour\": \"Y\", "
                            "\"error_budget\": 0.1, \"renderers\": [\"gltf\"]}";

static double walter_fn(void *ctx, const double i[3], const double o[3])
{
    return gn_walter_value(ctx, i, o);
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    size_t got = b ? fread(b, 1, (size_t)n, f) : 0;
    fclose(f);
    if (b)
        b[got] = 0;
    return b;
}

/* The cells of the rows of the first table after the acquisition heading: up to 4 rows of
 * 7 cells (plan, samples, duration s, duration h, rel R, rel T, wall s). */
static int md_rows(const char *md, char cell[4][7][128])
{
    const char *p = strstr(md, "## Acquisition");
    if (!p || !(p = strstr(p, "\n| plan |")))
        return -1;
    p = strchr(p + 1, '\n');            /* header */
    p = p ? strchr(p + 1, '\n') : NULL; /* separator */
    int n = 0;
    while (p && p[1] == '|' && n < 4) {
        p += 2;
        for (int k = 0; k < 7; k++) {
            while (*p == ' ')
                p++;
            const char *q = strchr(p, '|');
            if (!q)
                return -1;
            size_t len = (size_t)(q - p);
            while (len && p[len - 1] == ' ')
                len--;
            snprintf(cell[n][k], 128, "%.*s", (int)len, p);
            p = q + 1;
        }
        n++;
        p = strchr(p, '\n');
    }
    return n;
}

int main(void)
{
    char dir[] = "/tmp/gn-test-acqrep-XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char db[256], out[256], art[256], path[512];
    snprintf(db, sizeof db, "%s/session.db", dir);
    snprintf(out, sizeof out, "%s/report", dir);
    snprintf(art, sizeof art, "%s/process", dir);

    gn_walter_params wp = {.model = GN_MODEL_WALTER,
                           .kd = 0.05,
                           .ksr = 0.9,
                           .f0r = 0.5,
                           .alpha_r = 0.03,
                           .kst = 0,
                           .f0t = 0.04,
                           .alpha_t = 0.1,
                           .eta_i = 1,
                           .eta_o = 1.5,
                           .kdt = 0};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_walter_init(&m, &wp, &e) == 0, "%s", e.msg);
    gn_sim_measure_cfg mc = {.db_path = db, .sample_fn = walter_fn, .sample_ctx = &m};
    gn_sim_measure_result mr;
    CHECK_MSG(gn_sim_measure(&mc, plan, strlen(plan), &mr, &e) == 0, "%s", e.msg);
    CHECK_MSG(!strcmp(mr.state, GN_STATE_DONE), "%s: %s", mr.state, mr.reason);

    gn_scene sc;
    CHECK_MSG(gn_scene_parse("scene.json", scene, strlen(scene), &sc, &e) == 0, "%s", e.msg);
    gn_report_opts o = {.out_dir = out, .artifacts_dir = art, .quick = 1, .scene = &sc};
    gn_report_result *r = calloc(1, sizeof *r);
    CHECK_MSG(gn_report(db, mr.run, &o, r, &e) == 0, "%s", e.msg);
    fprintf(stderr, "report in %.1f s (%s)\n", r->seconds, r->timing);
    CHECK(r->nacq == 2);
    for (int k = 0; k < r->nacq; k++)
        fprintf(stderr, "  %s: %lld samples, %.1f s, rel RMS R %.4g, wall %.2f s\n", r->acq[k].plan,
                r->acq[k].samples, r->acq[k].duration_s, r->acq[k].rel_rms_r, r->acq[k].wall_s);
    if (r->nacq == 2) {
        CHECK(r->acq[1].samples > r->acq[0].samples);
        CHECK(r->acq[1].duration_s > r->acq[0].duration_s);
        CHECK(isnan(r->acq[0].peak_step) && r->acq[1].peak_step == 0.25);
        CHECK(r->acq[0].track_step == 20 && r->acq[1].track_step == 10);
        CHECK(isfinite(r->acq[0].rel_rms_r) && isfinite(r->acq[1].rel_rms_r));
        CHECK_MSG(r->acq[1].rel_rms_r <= r->acq[0].rel_rms_r, "dense %g, sparse %g",
                  r->acq[1].rel_rms_r, r->acq[0].rel_rms_r);
        CHECK(isnan(r->acq[0].rel_rms_t) && isnan(r->acq[1].rel_rms_t));
    }

    /* report.json against report.md and the result */
    snprintf(path, sizeof path, "%s/report.json", out);
    json_error_t je;
    json_t *j = json_load_file(path, 0, &je);
    json_t *a = json_object_get(j, "acquisition");
    CHECK(json_is_array(a) && json_array_size(a) == 2);
    CHECK(json_is_array(json_object_get(j, "table"))); /* table.c's part kept */
    snprintf(path, sizeof path, "%s/report.md", out);
    char *md = slurp(path);
    char cell[4][7][128];
    int nrows = md ? md_rows(md, cell) : -1;
    CHECK(nrows == 2);
    for (int k = 0; k < nrows && k < (int)json_array_size(a) && k < r->nacq; k++) {
        json_t *w = json_array_get(a, (size_t)k);
        CHECK(!strcmp(json_string_value(json_object_get(w, "plan")), cell[k][0]));
        long long ns = json_integer_value(json_object_get(w, "samples"));
        CHECK(ns == atoll(cell[k][1]) && ns == r->acq[k].samples);
        double dur = json_number_value(json_object_get(w, "duration_s"));
        CHECK_NEAR(atof(cell[k][2]), dur, 0, 0.051);
        CHECK_NEAR(atof(cell[k][3]), dur / 3600, 0, 0.00051);
        CHECK(dur == r->acq[k].duration_s);
        double rr = json_number_value(json_object_get(w, "rel_rms_r"));
        CHECK_NEAR(atof(cell[k][4]), rr, 5.1e-4, 0);
        CHECK(rr == r->acq[k].rel_rms_r);
        CHECK(json_is_null(json_object_get(w, "rel_rms_t")) && !strcmp(cell[k][5], "–"));
        double ws = json_number_value(json_object_get(w, "wall_s"));
        CHECK_NEAR(atof(cell[k][6]), ws, 0, 0.0051);
    }
    free(md);
    json_decref(j);

    /* the plot */
    snprintf(path, sizeof path, "%s/acq_time.png", out);
    cairo_surface_t *s = cairo_image_surface_create_from_png(path);
    CHECK(cairo_surface_status(s) == CAIRO_STATUS_SUCCESS);
    CHECK(cairo_image_surface_get_width(s) > 300 && cairo_image_surface_get_height(s) > 200);
    cairo_surface_destroy(s);
    snprintf(path, sizeof path, "%s/index.html", out);
    char *html = slurp(path);
    CHECK(html && strstr(html, "acquisition error against measurement duration"));
    free(html);
    free(r);

    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    CHECK(system(cmd) == 0);
    gn_report_release_caches();
    return check_done("test_acq_report");
}
