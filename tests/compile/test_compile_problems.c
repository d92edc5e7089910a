/* test_compile_problems.c — the plan compiler's problems, each with the JSON path and the
 * message a user sees: an incident θ beyond the sample_theta soft limits and a φ beyond
 * the sample_phi ones (fatal, naming the direction's path and the limits of the
 * instrument config given), an isotropic sample measured at several φ (a warning that
 * counts the extra directions by hand: every direction after the first whose φ differs
 * from the first's, normal incidence aside); darks and references every k steps counted
 * by hand, the program's shape and the warm-up time from the lamp's figures (a zero
 * warm_band meaning the default 0.5 %); and the step kind names. */
#include "check.h"
#include "daemon.h"
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int compile(const char *text, const gn_sim_config *c, gn_program *g)
{
    gn_plan p;
    gn_err e;
    gn_err_clear(&e);
    if (gn_plan_parse(&p, text, strlen(text), "p.json", &e)) {
        fprintf(stderr, "parse: %s\n", e.msg);
        return -1;
    }
    int rc = gn_plan_compile(&p, &c->model, g, &e);
    if (rc)
        fprintf(stderr, "compile: %s\n", e.msg);
    gn_plan_free(&p);
    return rc;
}

/* The first problem of g is (fatal, path, what). */
static void problem_is(const gn_program *g, int fatal, const char *path, const char *what)
{
    CHECK_MSG(g->nproblem >= 1, "no problem, expected %s: %s", path, what);
    if (g->nproblem < 1)
        return;
    CHECK_MSG(g->problem[0].fatal == fatal && strcmp(g->problem[0].path, path) == 0 &&
                  strcmp(g->problem[0].what, what) == 0,
              "got %d %s: %s\n  want %d %s: %s", g->problem[0].fatal, g->problem[0].path,
              g->problem[0].what, fatal, path, what);
}

int main(void)
{
    gn_sim_config c;
    gn_program g;
    char want[256];

    /* θi 70 with sample_theta limited to 60. */
    gn_sim_config_default(&c);
    c.model.axis[GN_AX_SAMPLE_THETA].soft_hi = 60;
    if (compile("{\"sample\":{\"name\":\"s\"},\"incident\":{\"list\":[[30,0],[70,0]]}}", &c, &g) ==
        0) {
        snprintf(want, sizeof want, "theta_i 70 outside sample_theta soft limits [%g, 60]",
                 c.model.axis[GN_AX_SAMPLE_THETA].soft_lo);
        problem_is(&g, 1, "$.incident.list[1]", want);
        CHECK(g.fatal == 1);
        gn_program_free(&g);
    }
    /* φi 120 with sample_phi limited to 90 (θ inside its limits). */
    gn_sim_config_default(&c);
    c.model.axis[GN_AX_SAMPLE_PHI].soft_hi = 90;
    if (compile("{\"sample\":{\"name\":\"s\",\"symmetry\":\"anisotropic\"},\"incident\":{\"list\":"
                "[[30,0],[30,45],[30,120]]}}",
                &c, &g) == 0) {
        snprintf(want, sizeof want, "phi_i 120 outside sample_phi soft limits [%g, 90]",
                 c.model.axis[GN_AX_SAMPLE_PHI].soft_lo);
        problem_is(&g, 1, "$.incident.list[2]", want);
        CHECK(g.fatal == 1);
        gn_program_free(&g);
    }
    /* An isotropic sample at φ 0, 90, 180 (θ 30, 30, 45) and at normal incidence: two
     * extra directions (θ 0 does not count), a warning only. */
    gn_sim_config_default(&c);
    if (compile("{\"sample\":{\"name\":\"s\"},\"incident\":{\"list\":[[30,0],[30,90],[0,45],"
                "[45,180]]}}",
                &c, &g) == 0) {
        problem_is(&g, 0, "$.incident",
                   "isotropic sample measured at more than one phi_i (2 extra directions)");
        CHECK(g.fatal == 0 && g.nstep > 0);
        gn_program_free(&g);
    }
    /* The same directions on an anisotropic sample: no warning at all. */
    if (compile("{\"sample\":{\"name\":\"s\",\"symmetry\":\"anisotropic\"},\"incident\":{\"list\":"
                "[[30,0],[30,90],[0,45],[45,180]]}}",
                &c, &g) == 0) {
        CHECK_MSG(g.nproblem == 0, "%zu problems: %s", g.nproblem,
                  g.nproblem ? g.problem[0].what : "");
        gn_program_free(&g);
    }

    /* Darks and references by step count only (every_s 0): before tracks 0, k, 2k, ...,
     * so ceil(ntrack / k) of each; the program is warm-up, home, then per track its dark
     * and reference (when due) and the track itself. */
    static const struct {
        int dark_k, ref_k;
    } cad[] = {{1, 1}, {2, 3}, {5, 0}};
    for (size_t k = 0; k < sizeof cad / sizeof cad[0]; k++) {
        char text[512];
        snprintf(text, sizeof text,
                 "{\"sample\":{\"name\":\"s\"},\"incident\":{\"list\":[[30,0]]},"
                 "\"scan\":{\"track_step\":15},\"lamp\":{\"warmup_s\":0},"
                 "\"dark\":{\"every_s\":0,\"every_steps\":%d},"
                 "\"reference\":{\"every_s\":0,\"every_steps\":%d}}",
                 cad[k].dark_k, cad[k].ref_k);
        gn_sim_config_default(&c);
        if (compile(text, &c, &g))
            continue;
        size_t nt = g.ntrack;
        size_t want_d = (nt + (size_t)cad[k].dark_k - 1) / (size_t)cad[k].dark_k;
        size_t want_r = cad[k].ref_k ? (nt + (size_t)cad[k].ref_k - 1) / (size_t)cad[k].ref_k : 1;
        CHECK_MSG(nt > 3 && g.ndark == want_d && g.nref == want_r,
                  "every %d/%d: %zu tracks, %zu darks (want %zu), %zu references (want %zu)",
                  cad[k].dark_k, cad[k].ref_k, nt, g.ndark, want_d, g.nref, want_r);
        CHECK(g.nstep == 2 + g.ndark + g.nref + nt);
        CHECK(g.step[0].kind == GN_STEP_WARMUP && g.step[1].kind == GN_STEP_HOME);
        CHECK(g.step[2].kind == GN_STEP_DARK && g.step[3].kind == GN_STEP_REFERENCE &&
              g.step[4].kind == GN_STEP_TRACK);
        /* warmup_s 0: the warm-up lasts what the lamp needs, tau * ln(1 / warm_band) */
        CHECK_NEAR(g.step[0].t_dur, c.model.lamp.warmup_tau * log(1.0 / c.model.lamp.warm_band), 1e-12, 0);
        gn_program_free(&g);
    }
    /* A warm_band of 0 means the default band, 0.5 %. */
    gn_sim_config_default(&c);
    c.model.lamp.warm_band = 0;
    if (compile("{\"sample\":{\"name\":\"s\"},\"incident\":{\"list\":[[30,0]]},"
                "\"lamp\":{\"warmup_s\":0}}",
                &c, &g) == 0) {
        CHECK_NEAR(g.step[0].t_dur, c.model.lamp.warmup_tau * log(1.0 / 0.005), 1e-12, 0);
        gn_program_free(&g);
    }

    CHECK(strcmp(gn_step_kind_name(GN_STEP_WARMUP), "warmup") == 0);
    CHECK(strcmp(gn_step_kind_name(GN_STEP_HOME), "home") == 0);
    CHECK(strcmp(gn_step_kind_name(GN_STEP_DARK), "dark") == 0);
    CHECK(strcmp(gn_step_kind_name(GN_STEP_REFERENCE), "reference") == 0);
    CHECK(strcmp(gn_step_kind_name(GN_STEP_TRACK), "track") == 0);
    CHECK(strcmp(gn_step_kind_name((gn_step_kind)99), "?") == 0);
    return check_done("test_compile_problems");
}
