/* test_export_gltf.c — the glTF export checked by its ecosystem's own validator (issue 12
 * §5): a Walter fit of a synthetic set (gn_fit_synth from a known model) is exported as
 * glTF and the file is run through the Khronos glTF-Validator (npm gltf-validator pinned
 * in tools/gltf, `node tools/gltf/validate.mjs FILE`): 0 errors required, the report goes
 * to the test output. The validator must also fail today's old material-only JSON
 * ("Property 'asset' must be defined"), assembled here by hand, so a validator that
 * accepts everything (or is missing: node's exit status is then non-zero) fails the test. */
#include "check.h"
#include "export.h"
#include "fit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

/* Run the validator on path; its output (at most n bytes) into out. Returns the exit
 * status (-1: could not run or killed). */
static int validate(const char *path, char *out, size_t n)
{
    char cmd[8600];
    snprintf(cmd, sizeof cmd, "node '%s/tools/gltf/validate.mjs' '%s' 2>&1", GN_SOURCE_DIR, path);
    FILE *p = popen(cmd, "r");
    if (!p)
        return -1;
    size_t k = fread(out, 1, n - 1, p);
    out[k] = 0;
    int st = pclose(p);
    fprintf(stderr, "$ %s\n%s", cmd, out);
    return st != -1 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int main(void)
{
    gn_err e;
    gn_err_clear(&e);
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/tests/export-gltf", GN_BINARY_DIR);
    CHECK(mkdir(dir, 0777) == 0 || access(dir, W_OK) == 0);

    /* the synthetic set: a frosted transmitting sample, the fit of it */
    gn_walter_params tp;
    memset(&tp, 0, sizeof tp);
    tp.model = GN_MODEL_WALTER;
    tp.kd = 0.04, tp.ksr = 1, tp.f0r = 0.04, tp.alpha_r = tp.alpha_rx = tp.alpha_ry = 0.15;
    tp.kst = 0.9, tp.f0t = 0.04, tp.alpha_t = 0.25, tp.eta_i = 1, tp.eta_o = 1.5, tp.kdt = 0.02;
    gn_walter truth;
    CHECK_MSG(gn_walter_init(&truth, &tp, &e) == 0, "%s", e.msg);
    static const double th[3] = {0, 30, 60};
    gn_fit_synth_spec sp = {th, NULL, 3, 600, 80, 10, 5, 85, 0.02, 1e-4, 0, 7};
    gn_fit_data d;
    gn_fit_data_init(&d);
    CHECK_MSG(gn_fit_synth(&d, &truth, &sp, &e) == 0, "%s", e.msg);
    CHECK_MSG(gn_fit_data_weights(&d, 8, &e) == 0, "%s", e.msg);
    gn_fit_data_hold_out(&d, 0.1, 1);
    gn_fit_opts o;
    gn_fit_opts_default(&o);
    o.variant = GN_FIT_PHYSICAL;
    o.nthreads = 2;
    gn_fit_result r;
    memset(&r, 0, sizeof r);
    CHECK_MSG(gn_fit_walter(&d, &o, &r, &e) == 0, "%s", e.msg);
    fprintf(stderr,
            "fit: alpha_r %.4f alpha_t %.4f eta %.4f, held-out rel-RMS %.4f (%zu samples)\n",
            r.model.nl.alpha_rx, r.model.nl.alpha_t, r.model.nl.eta, r.held.rel_rms, d.n);
    CHECK_NEAR(r.model.nl.alpha_t, 0.25, 0.1, 0);

    /* the export, then the validator */
    char *notes = NULL;
    gn_export_repr rep = {GN_EXPORT_FIT, &r, NULL};
    gn_export_files fl;
    CHECK_MSG(gn_export_repr_write(&rep, GN_EXPORT_GLTF, dir, "walter", NULL, &fl, &notes, &e) == 0,
              "%s", e.msg);
    CHECK(fl.n == 1 && strcmp(fl.name[0], "walter.gltf") == 0);
    free(notes);
    char path[8400], out[65536];
    snprintf(path, sizeof path, "%s/walter.gltf", dir);
    int st = validate(path, out, sizeof out);
    CHECK_MSG(st == 0, "glTF-Validator exit status %d on %s", st, path);
    CHECK_MSG(strstr(out, ": 0 errors,") != NULL, "glTF-Validator reports errors on %s", path);
    CHECK(strstr(out, "glTF-Validator 2.0.0-dev.3.10") != NULL); /* the pinned one ran */

    /* the validator can fail: the old material-only file */
    snprintf(path, sizeof path, "%s/old-material-only.gltf", dir);
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (f) {
        fputs("{\"materials\": [{\"name\": \"walter\", \"pbrMetallicRoughness\": "
              "{\"metallicFactor\": 0, \"roughnessFactor\": 0.4}}]}\n",
              f);
        fclose(f);
    }
    st = validate(path, out, sizeof out);
    CHECK_MSG(st == 1, "glTF-Validator exit status %d on the old file", st);
    CHECK(strstr(out, "Property 'asset' must be defined") != NULL);
    remove(path);

    gn_fit_result_free(&r);
    gn_fit_data_free(&d);
    return check_done("test_export_gltf");
}
