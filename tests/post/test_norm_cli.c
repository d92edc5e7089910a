/* test_norm_cli.c — the chain through the real gonio binary on a synthetic goniod capture
 * (walter-iso-like, θi 30° and 60°, both hemispheres): `gonio normalise RUN --db DB
 * [--json]` (figures, exit codes 0/1/2 with one stderr line), then `gonio fit walter --db
 * DB --run RUN` on the normalised run recovers αr, αt and η within 3 % (issue 9 §4) and
 * leaves out the flagged samples, and `gonio export mountain RUN --db DB --dir D` writes
 * BSDF files (not [uA]) with every normalised sample. */
#include "check.h"
#include "cli_run.h"
#include "normtest.h"

#include <jansson.h>
#include <stdio.h>
#include <sys/stat.h>

static long count_lines(const char *path, long *data)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    char line[512];
    long n = 0;
    *data = 0;
    while (fgets(line, sizeof line, f)) {
        n++;
        *data += line[0] != '#';
    }
    fclose(f);
    return n;
}

int main(void)
{
    const char *tmp = GN_BINARY_DIR "/test_norm_cli.d";
    mkdir(tmp, 0777);
    char db[512], dir[512], path[1024];
    snprintf(db, sizeof db, "%s/cap.db", tmp);
    snprintf(dir, sizeof dir, "%s/export", tmp);
    gn_walter_params p = cap_walter_params;
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    static const double ti[] = {30, 60};
    cap_spec sp;
    cap_defaults(&sp);
    sp.model = &m;
    sp.n_inc = 2;
    sp.theta_i = ti;
    sp.dtheta = 1.5;
    sp.dphi = 3;
    sp.ref_every = 10;
    sp.dark_every = 15;
    sp.flag_frac = 0.005;
    cap_out co;
    CHECK(cap_build(db, &sp, &co) == 0);

    static cli_result r;
    cli_run(&r, tmp, "normalise %lld --db %s --json", (long long)co.run, db);
    CHECK_MSG(r.status == 0, "%s", r.err);
    json_error_t je;
    json_t *o = json_loads(r.out, 0, &je);
    CHECK(json_integer_value(json_object_get(o, "streams")) == 4);
    CHECK(json_integer_value(json_object_get(o, "samples")) == (json_int_t)co.primary);
    CHECK(json_integer_value(json_object_get(o, "flagged")) == (json_int_t)co.flagged);
    CHECK(json_integer_value(json_object_get(o, "references")) >= 3);
    CHECK(json_integer_value(json_object_get(o, "dark_gains")) == sp.ngain);
    CHECK(json_is_true(json_object_get(o, "shot_known")));
    json_t *drift = json_object_get(o, "drift");
    double lo = json_number_value(json_object_get(drift, "min_rel"));
    double hi = json_number_value(json_object_get(drift, "max_rel"));
    CHECK(lo < 1 && hi > 1 && hi - lo > 0.03 && hi - lo < 0.06);
    CHECK(json_is_number(json_object_get(o, "wall_s")));
    json_decref(o);

    cli_run(&r, tmp, "normalise %lld --db %s", (long long)co.run, db);
    CHECK(r.status == 0 && strstr(r.out, "4 streams") && strstr(r.out, "replaced 4"));
    cli_run(&r, tmp, "normalise --db %s", db);
    CHECK(r.status == 2);
    cli_run(&r, tmp, "normalise 1");
    CHECK(r.status == 2 && strstr(r.err, "--db is required"));
    cli_run(&r, tmp, "normalise 7 --db %s", db);
    CHECK(r.status == 1 && strstr(r.err, "no run 7") &&
          strchr(r.err, '\n') == strrchr(r.err, '\n'));
    cli_run(&r, tmp, "normalise --help");
    CHECK(r.status == 0 && strstr(r.out, "usage: gonio normalise"));

    /* the fit on the normalised run */
    cli_run(&r, tmp, "fit walter --db %s --run %lld --out %s/fit.json --quiet", db,
            (long long)co.run, tmp);
    CHECK_MSG(r.status == 0, "%s", r.err);
    CHECK(strstr(r.out, "left out") != NULL); /* the flagged samples */
    snprintf(path, sizeof path, "%s/fit.json", tmp);
    o = json_load_file(path, 0, &je);
    json_t *par = json_object_get(o, "parameters");
    double ar = json_number_value(json_object_get(par, "alpha_r"));
    double at = json_number_value(json_object_get(par, "alpha_t"));
    double eta = json_number_value(json_object_get(par, "eta_o")) /
                 json_number_value(json_object_get(par, "eta_i"));
    fprintf(stderr, "fit: alpha_r %.5f alpha_t %.5f eta %.5f\n", ar, at, eta);
    CHECK_NEAR(ar, 0.15, 0.03, 0);
    CHECK_NEAR(at, 0.25, 0.03, 0);
    CHECK_NEAR(eta, 1.5, 0.03, 0);
    json_t *data = json_object_get(o, "data");
    CHECK(json_integer_value(json_object_get(data, "dropped_flagged")) == (json_int_t)co.flagged);
    json_decref(o);

    /* the export */
    cli_run(&r, tmp, "export mountain %lld --db %s --dir %s", (long long)co.run, db, dir);
    CHECK_MSG(r.status == 0, "%s", r.err);
    static const char *files[] = {"r_30_000.txt", "t_30_000.txt", "r_60_000.txt", "t_60_000.txt"};
    long total = 0;
    for (int k = 0; k < 4; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, files[k]);
        long data_lines = 0;
        CHECK(count_lines(path, &data_lines) > 0);
        total += data_lines;
        FILE *f = fopen(path, "r");
        char buf[4096] = {0};
        if (f) {
            size_t got = fread(buf, 1, sizeof buf - 1, f);
            buf[got] = 0;
            fclose(f);
        }
        CHECK(strstr(buf, "#format:") && strstr(buf, "BSDF") && !strstr(buf, "[uA]"));
        CHECK(strstr(buf, "normalised_from_stream") != NULL);
    }
    CHECK(total == (long)co.primary);
    cap_remove(db);
    return check_done("test_norm_cli");
}
