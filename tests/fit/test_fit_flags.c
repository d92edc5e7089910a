/* test_fit_flags.c — the model-mismatch cases of issue §4 on the test data sets: the physical
 * Walter fit of thin-sheet must flag the misfit (a bound hit or residual structure), the
 * isotropic fit of aniso must flag anisotropy, the thin-sheet variant must fit thin-sheet
 * within the noise (held-out error no worse than the truth's own), and --variant auto must
 * pick the right variant for walter-iso and thin-sheet. To stay within the time budget the
 * fits train on a hashed 30 % of each set (the rest is held out). */
#include "fitdata.h"

static int load(gn_fit_data *d, const char *name, double held)
{
    gn_err e;
    gn_err_clear(&e);
    gn_fit_data_init(d);
    int rc = fd_load_set(d, name, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    CHECK(gn_fit_data_weights(d, 8, &e) == 0);
    gn_fit_data_hold_out(d, held, 11);
    return rc;
}

static gn_fit_result fit(const gn_fit_data *d, gn_fit_variant v, const char *tag)
{
    gn_fit_opts o;
    gn_fit_opts_default(&o);
    o.variant = v;
    o.subsample = 20000;
    o.max_iter = 40;
    gn_fit_result r;
    gn_err e;
    gn_err_clear(&e);
    int rc = gn_fit_walter(d, &o, &r, &e);
    CHECK_MSG(rc == 0, "%s: %s", tag, e.msg);
    if (rc)
        memset(&r, 0, sizeof r);
    fd_print(tag, &r);
    return r;
}

int main(void)
{
    gn_fit_data d;
    gn_walter_params tp = {0};
    gn_walter truth;
    gn_err e;
    gn_err_clear(&e);

    /* thin-sheet: physical flags the misfit; thin fits within the noise; auto picks thin */
    load(&d, "thin-sheet", 0.7);
    CHECK(fd_truth("thin-sheet", &tp) == 0);
    CHECK(gn_walter_init(&truth, &tp, &e) == 0);
    gn_fit_errors te = gn_fit_errors_of(&d, &truth, 1);
    fprintf(stderr, "thin-sheet truth held-out: rel %.4g log %.4g\n", te.rel_rms, te.log_rms);
    gn_fit_result r = fit(&d, GN_FIT_PHYSICAL, "thin-sheet physical");
    CHECK(r.flags & (GN_FLAG_AT_BOUND | GN_FLAG_RESIDUAL_STRUCTURE));
    CHECK(r.held.rel_rms > 10 * te.rel_rms);
    gn_fit_result_free(&r);
    r = fit(&d, GN_FIT_THIN, "thin-sheet thin");
    CHECK(!(r.flags & (GN_FLAG_AT_BOUND | GN_FLAG_RESIDUAL_STRUCTURE | GN_FLAG_ANISOTROPY)));
    CHECK_MSG(r.held.rel_rms < 1.02 * te.rel_rms && r.held.log_rms < 1.02 * te.log_rms,
              "thin fit held-out %g/%g vs truth %g/%g", r.held.rel_rms, r.held.log_rms,
              te.rel_rms, te.log_rms);
    CHECK(fd_rel(r.params.alpha_t, tp.alpha_t) < 0.02);
    CHECK(fd_rel(r.p[GN_FP_T], tp.kst * (1 - tp.f0t)) < 0.02);
    CHECK(fabs(r.params.kdt - tp.kdt) < 0.002);
    gn_fit_result_free(&r);
    r = fit(&d, GN_FIT_AUTO, "thin-sheet auto");
    CHECK(r.variant == GN_FIT_THIN);
    CHECK(r.variant_log_rms[GN_FIT_THIN] < r.variant_log_rms[GN_FIT_PHYSICAL]);
    gn_fit_result_free(&r);
    gn_fit_data_free(&d);

    /* aniso: the isotropic fit flags anisotropy */
    load(&d, "aniso", 0.7);
    r = fit(&d, GN_FIT_PHYSICAL, "aniso physical");
    CHECK(r.flags & GN_FLAG_ANISOTROPY);
    CHECK(r.flags & GN_FLAG_RESIDUAL_STRUCTURE);
    gn_fit_result_free(&r);
    gn_fit_data_free(&d);

    /* walter-iso: auto keeps the physical form (the cal form adds back-facing microfacets) */
    load(&d, "walter-iso", 0.7);
    r = fit(&d, GN_FIT_AUTO, "walter-iso auto");
    CHECK(r.variant == GN_FIT_PHYSICAL);
    CHECK(!(r.flags & (GN_FLAG_AT_BOUND | GN_FLAG_RESIDUAL_STRUCTURE | GN_FLAG_ANISOTROPY)));
    gn_fit_result_free(&r);
    gn_fit_data_free(&d);
    return check_done("test_fit_flags");
}
