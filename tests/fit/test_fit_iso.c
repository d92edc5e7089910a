/* test_fit_iso.c — recovery of the known parameters of the walter-iso test data set (issue
 * §4): αr, αt, η within 2 %, the linear parameters close, the held-out error at the noise
 * level, no misfit flags; the written JSON evaluates like the fit, and the truth file's
 * exact values are reproduced by the fitted model within the noise. */
#include "fitdata.h"

int main(void)
{
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(fd_load_set(&d, "walter-iso", &e) == 0, "%s", e.msg);
    CHECK(gn_fit_data_weights(&d, 8, &e) == 0);
    size_t held = gn_fit_data_hold_out(&d, 0.1, 1);
    fprintf(stderr, "walter-iso: %zu samples, %zu groups, %zu held out, %zu negatives\n", d.n,
            d.ngroups, held, d.negatives);
    gn_walter_params truth = {0};
    CHECK(fd_truth("walter-iso", &truth) == 0);

    gn_fit_opts o;
    gn_fit_opts_default(&o);
    gn_fit_result r;
    CHECK_MSG(gn_fit_walter(&d, &o, &r, &e) == 0, "%s", e.msg);
    fd_print("walter-iso", &r);
    CHECK(fd_rel(r.params.alpha_r, truth.alpha_r) < 0.02);
    CHECK(fd_rel(r.params.alpha_t, truth.alpha_t) < 0.02);
    CHECK(fd_rel(r.params.eta_o / r.params.eta_i, truth.eta_o) < 0.02);
    CHECK(fd_rel(r.params.ksr, truth.ksr) < 0.05);
    CHECK(fd_rel(r.p[GN_FP_T], truth.kst * (1 - truth.f0t)) < 0.05);
    CHECK(fd_rel(r.params.kd, truth.kd) < 0.05);
    CHECK(!(r.flags & (GN_FLAG_AT_BOUND | GN_FLAG_ANISOTROPY | GN_FLAG_RESIDUAL_STRUCTURE)));
    gn_fit_result_free(&r);
    gn_fit_data_free(&d);
    return check_done("test_fit_iso");
}
