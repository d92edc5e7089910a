/* test_fit_rank.c — the consequence of test_fit_invar's invariances on data: at the
 * walter-iso truth the naive 9-parameter least-squares problem is rank-deficient
 * (reciprocal condition of its scaled JᵀJ at round-off level) while the reduced one is
 * well-conditioned — a regression guard for the formulation. */
#include "fitdata.h"
#include "../../fit/internal.h"

static void check_rank(void)
{
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_err e;
    gn_err_clear(&e);
    CHECK(fd_load_set(&d, "walter-iso", &e) == 0);
    CHECK(gn_fit_data_weights(&d, 8, &e) == 0);
    gn_fit_data_hold_out(&d, 0.8, 5); /* 20 % is plenty for a Jacobian */
    gn_walter_params p = {0};
    CHECK(fd_truth("walter-iso", &p) == 0);
    double naive = gn_fit_rcond_at(&d, &p, 1), reduced = gn_fit_rcond_at(&d, &p, 0);
    fprintf(stderr, "rcond of scaled JtJ at the truth: naive 9-parameter %.3g, reduced %.3g\n",
            naive, reduced);
    CHECK(naive < 1e-12);
    CHECK(reduced > 1e-4);
    gn_fit_data_free(&d);
}

int main(void)
{
    check_rank();
    return check_done("test_fit_rank");
}
