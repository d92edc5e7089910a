/* test_compile_problems.c — the plan compiler's problems, each with the JSON path and the
 * message a user sees: an incident θ beyond the sample_theta soft limits and a φ beyond
 * the sample_phi ones (fatal, naming the direction's path and the limits of the
 * instrument config given), an isotropic sample measured at several φ (a warning that
 * counts the extra directions by hand: every direction after the first whose φ differs
 * from the first's, normal incidence aside); and the step kind names. */
#include "check.h"
#include "daemon.h"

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
    int rc = gn_plan_compile(&p, c, g, &e);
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
    c.axis[GN_AX_SAMPLE_THETA].soft_hi = 60;
    if (compile("{\"sample\":{\"name\":\"s\"},\"incident\":{\"list\":[[30,0],[70,0]]}}", &c, &g) ==
        0) {
        snprintf(want, sizeof want, "theta_i 70 outside sample_theta soft limits [%g, 60]",
                 c.axis[GN_AX_SAMPLE_THETA].soft_lo);
        problem_is(&g, 1, "$.incident.list[1]", want);
        CHECK(g.fatal == 1);
        gn_program_free(&g);
    }
    /* φi 120 with sample_phi limited to 90 (θ inside its limits). */
    gn_sim_config_default(&c);
    c.axis[GN_AX_SAMPLE_PHI].soft_hi = 90;
    if (compile("{\"sample\":{\"name\":\"s\",\"symmetry\":\"anisotropic\"},\"incident\":{\"list\":"
                "[[30,0],[30,45],[30,120]]}}",
                &c, &g) == 0) {
        snprintf(want, sizeof want, "phi_i 120 outside sample_phi soft limits [%g, 90]",
                 c.axis[GN_AX_SAMPLE_PHI].soft_lo);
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

    CHECK(strcmp(gn_step_kind_name(GN_STEP_WARMUP), "warmup") == 0);
    CHECK(strcmp(gn_step_kind_name(GN_STEP_HOME), "home") == 0);
    CHECK(strcmp(gn_step_kind_name(GN_STEP_DARK), "dark") == 0);
    CHECK(strcmp(gn_step_kind_name(GN_STEP_REFERENCE), "reference") == 0);
    CHECK(strcmp(gn_step_kind_name(GN_STEP_TRACK), "track") == 0);
    CHECK(strcmp(gn_step_kind_name((gn_step_kind)99), "?") == 0);
    return check_done("test_compile_problems");
}
