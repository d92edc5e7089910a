/* test_export_eval.c — exports of a Walter fit re-evaluated in C with each target's own conventions
 * (issue §3–§4): the RADIANCE .cal transcription equals the fit for all three variants; the
 * Mitsuba evaluator (eval() = f·|cos θ|, divided back), pbrt's (remaproughness false,
 * height-correlated G, 1/η²) and glTF's (α = roughness², mirrored thin lobe) agree with
 * the fit where the target can represent it (a Lambert-only model exactly; the GGX lobes
 * within the stated Fresnel/G differences; glTF's reflection of a thin fit exactly); the
 * files are written with their "not representable" lists; the fit JSON reloads to the
 * same model. */
#include "check.h"
#include "export.h"
#include "fit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>
#include <unistd.h>

static gn_fit_result make(gn_model model, double kd, double ksr, double f0r, double ar, double kst,
                          double at, double eta, double kdt)
{
    gn_fit_result r;
    memset(&r, 0, sizeof r);
    gn_walter_params *p = &r.params;
    p->model = model;
    p->kd = kd, p->ksr = ksr, p->f0r = f0r, p->alpha_r = p->alpha_rx = p->alpha_ry = ar;
    p->eta_i = 1, p->eta_o = eta, p->f0t = pow((eta - 1) / (eta + 1), 2), p->kst = kst;
    p->alpha_t = at, p->kdt = kdt;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_walter_init(&r.model, p, &e) == 0, "%s", e.msg);
    r.variant = model == GN_MODEL_THIN ? GN_FIT_THIN : model == GN_MODEL_WALTER_CAL ? GN_FIT_CAL
                                                                                     : GN_FIT_PHYSICAL;
    for (int k = 0; k < GN_FP_N; k++)
        r.active[k] = 1;
    if (model == GN_MODEL_THIN)
        r.active[GN_FP_ETA] = 0;
    r.halfwidth_r_deg = 2 * 0.644 * ar * 180 / M_PI;
    r.halfwidth_t_deg = 0.644 * at * 180 / M_PI;
    return r;
}

static double urand(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) * 0x1.0p-53;
}

/* max relative |export − fit| over random pairs (sides as asked), where the fit > floor */
static double compare(const gn_fit_result *r, gn_export_target t, int trans, double floor_)
{
    uint64_t s = 17;
    double worst = 0;
    for (int k = 0; k < 20000; k++) {
        double i[3], o[3];
        gn_dir_from_pab(85 * urand(&s), 360 * urand(&s), i);
        gn_dir_from_pab(trans ? 95 + 85 * urand(&s) : 85 * urand(&s), 360 * urand(&s), o);
        if (k & 1) { /* light from the back too */
            i[2] = -i[2];
            o[2] = -o[2];
        }
        double f = gn_walter_value(&r->model, i, o), g = gn_export_eval(r, t, i, o);
        if (f > floor_)
            worst = fmax(worst, fabs(g - f) / f);
    }
    return worst;
}

/* ∫ f |cos θo| over the transmitted hemisphere for θi, for the fit and an export. */
static void trans_energy(const gn_fit_result *r, gn_export_target t, double ti, double *ef,
                         double *ex)
{
    double i[3];
    gn_dir_from_pab(ti, 0, i);
    *ef = *ex = 0;
    int n = 400;
    for (int a = 0; a < n; a++)
        for (int b = 0; b < 2 * n; b++) {
            double ct = (a + 0.5) / n, ph = 2 * M_PI * (b + 0.5) / (2 * n), st = sqrt(1 - ct * ct);
            double o[3] = {st * cos(ph), st * sin(ph), -ct};
            double dw = (1.0 / n) * (2 * M_PI / (2 * n)); /* dω = d(cos θ) dφ */
            *ef += gn_walter_value(&r->model, i, o) * ct * dw;
            *ex += gn_export_eval(r, t, i, o) * ct * dw;
        }
}

int main(void)
{
    gn_err e;
    gn_err_clear(&e);
    /* RADIANCE: the generated function equals the fit, every variant, both sides */
    gn_model models[3] = {GN_MODEL_WALTER, GN_MODEL_WALTER_CAL, GN_MODEL_THIN};
    for (int v = 0; v < 3; v++) {
        gn_fit_result r = make(models[v], 0.02, 0.9, 0.04, 0.08, 0.85, 0.15, 1.5, 0.03);
        double wr = compare(&r, GN_EXPORT_RADIANCE, 0, 0), wt = compare(&r, GN_EXPORT_RADIANCE, 1, 0);
        fprintf(stderr, "radiance %s: worst rel. difference reflection %.2g transmission %.2g\n",
                gn_model_name(models[v]), wr, wt);
        CHECK(wr < 1e-12 && wt < 1e-12);
    }
    /* a Lambert-only model is exact in every target (catches a missing /cos θ or /π) */
    gn_fit_result lam = make(GN_MODEL_WALTER, 0.3, 0, 0.04, 0.1, 0, 0.1, 1.5, 0);
    for (int t = 1; t < 4; t++) {
        double w = compare(&lam, (gn_export_target)t, 0, 0);
        fprintf(stderr, "%s Lambert: worst %.2g\n", gn_export_target_name((gn_export_target)t), w);
        CHECK(w < 1e-12);
    }
    /* GGX lobes: Mitsuba and pbrt against the physical fit with αr = αt */
    gn_fit_result ph = make(GN_MODEL_WALTER, 0.0, 0.0, 0.04, 0.15, 1.0, 0.15, 1.5, 0);
    for (int t = 1; t < 3; t++) {
        double ef, ex;
        for (double ti = 0; ti <= 60; ti += 30) {
            trans_energy(&ph, (gn_export_target)t, ti, &ef, &ex);
            fprintf(stderr, "%s: transmitted energy at %g deg: fit %.4f export %.4f\n",
                    gn_export_target_name((gn_export_target)t), ti, ef, ex);
            CHECK_MSG(fabs(ex - ef) < 0.05 * ef, "%s at %g", gn_export_target_name((gn_export_target)t),
                      ti);
        }
        double i[3], o[3]; /* the refracted peak at θi 30 */
        gn_dir_from_pab(30, 0, i);
        gn_dir_from_pab(180 - asin(0.5 / 1.5) * 180 / M_PI, 180, o);
        double f = gn_walter_value(&ph.model, i, o), g = gn_export_eval(&ph, t, i, o);
        fprintf(stderr, "%s: transmitted peak fit %.5g export %.5g\n",
                gn_export_target_name((gn_export_target)t), f, g);
        CHECK(fabs(g - f) < 0.1 * f);
    }
    /* glTF: the reflection of a thin fit is lossless (specularFactor = ksr, ior from f0r) */
    gn_fit_result th = make(GN_MODEL_THIN, 0.0, 0.9, 0.04, 0.2, 0.6, 0.2, 1.5, 0);
    double wg = compare(&th, GN_EXPORT_GLTF, 0, 0);
    fprintf(stderr, "gltf thin reflection: worst %.2g\n", wg);
    CHECK(wg < 1e-9);
    double i0[3] = {0, 0, 1}, o0[3] = {0, 0, -1};
    double f0 = gn_walter_value(&th.model, i0, o0), g0 = gn_export_eval(&th, GN_EXPORT_GLTF, i0, o0);
    fprintf(stderr, "gltf thin transmission at normal incidence: fit %.6g export %.6g\n", f0, g0);
    CHECK(fabs(g0 - f0) < 1e-9 * f0);

    /* files and lists */
    char dir[] = "/tmp/gonio-fit-export-XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    gn_fit_result w = make(GN_MODEL_WALTER, 0.02, 0.9, 0.04, 0.08, 0.85, 0.15, 1.5, 0.03);
    const char *ext[4] = {"rad", "mitsuba.xml", "pbrt", "gltf"};
    for (int t = 0; t < 4; t++) {
        char *notes = NULL;
        CHECK_MSG(gn_export_write(&w, (gn_export_target)t, dir, "m", &notes, &e) == 0, "%s", e.msg);
        CHECK(notes && strlen(notes) > 10);
        char path[4200];
        snprintf(path, sizeof path, "%s/m.%s", dir, ext[t]);
        struct stat st;
        CHECK_MSG(stat(path, &st) == 0 && st.st_size > 100, "%s", path);
        unlink(path);
        free(notes);
    }
    char path[4200];
    snprintf(path, sizeof path, "%s/m.cal", dir);
    unlink(path);
    snprintf(path, sizeof path, "%s/m.radiance.xml", dir);
    unlink(path);

    /* JSON round trip */
    snprintf(path, sizeof path, "%s/fit.json", dir);
    CHECK_MSG(gn_fit_json_write(&w, NULL, path, &e) == 0, "%s", e.msg);
    gn_walter back;
    gn_walter_params bp;
    CHECK_MSG(gn_fit_json_load(path, &back, &bp, &e) == 0, "%s", e.msg);
    uint64_t s = 5;
    double worst = 0;
    for (int k = 0; k < 5000; k++) {
        double i[3], o[3];
        gn_dir_from_pab(89 * urand(&s), 360 * urand(&s), i);
        gn_dir_from_pab(180 * urand(&s), 360 * urand(&s), o);
        double f = gn_walter_value(&w.model, i, o), g = gn_walter_value(&back, i, o);
        if (f > 0)
            worst = fmax(worst, fabs(g - f) / f);
    }
    fprintf(stderr, "json round trip: worst rel. difference %.2g\n", worst);
    CHECK(worst < 1e-14);
    unlink(path);
    rmdir(dir);
    return check_done("test_export_eval");
}
