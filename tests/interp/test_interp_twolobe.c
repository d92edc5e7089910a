/* test_interp_twolobe.c — a material one Walter lobe cannot represent: two GGX reflection
 * lobes of different roughness (α 0.05 and 0.3) plus a little Lambert, sampled on the
 * directions gn_fit_synth generates (its values replaced by the sum of the two reference
 * models of tests/bsdf/bsdf_ref.h, 1 % noise). The interpolant is judged as a data-driven
 * model: held-out error at the measured incidences and at unmeasured ones against the
 * exact sum, and the albedo against the sum of the two gn_walter_albedo quadratures. */
#include "check.h"
#include "interp_tu.h"

static double two(const gn_walter_params *a, const gn_walter_params *b, const double i[3],
                  const double o[3])
{
    return (double)(ref_f(a, i, o) + ref_f(b, i, o));
}

int main(void)
{
    gn_walter_params pa = {GN_MODEL_ANISO, 0.01, 0.5, 0.04, 0.05, 0.05, 0.05, 0, 0, 0.1, 1, 1.5, 0};
    gn_walter_params pb = {GN_MODEL_ANISO, 0.01, 0.6, 0.04, 0.3, 0.3, 0.3, 0, 0, 0.1, 1, 1.5, 0};
    gn_walter ma, mb;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&ma, &pa, &e) == 0 && gn_walter_init(&mb, &pb, &e) == 0);
    const double th[] = {0, 15, 30, 45, 60};
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_synth_spec sp = {th, NULL, 5, 6000, 3000, 15, 3, 88, 0, 0, 0, 11};
    CHECK(gn_fit_synth(&d, &ma, &sp, &e) == 0);
    uint64_t s = 5;
    for (size_t k = 0; k < d.n; k++) {
        double f = two(&pa, &pb, d.s[k].i, d.s[k].o);
        double g = sqrt(-2 * log(1 - tu_u01(&s))) * cos(2 * M_PI * tu_u01(&s));
        d.s[k].y = f * (1 + 0.01 * g);
    }
    CHECK(gn_fit_data_weights(&d, 8, &e) == 0);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    gn_interp *ip = NULL;
    gn_interp_stats st;
    int rc = gn_interp_build(&d, &o, &ip, &st, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return check_done("test_interp_twolobe");
    CHECK(st.symmetry == GN_SYM_ISO && st.nincident == 5);
    tu_err em = {0}, eu = {0};
    for (int k = 0; k < 5; k++) /* measured */
        for (int j = 0; j < 800; j++) {
            double i[3], ov[3];
            gn_dir_from_pab(th[k], 0, i);
            double z = cos(85 * M_PI / 180) + (1 - cos(85 * M_PI / 180)) * tu_u01(&s);
            double ph = 2 * M_PI * tu_u01(&s);
            ov[0] = sqrt(1 - z * z) * cos(ph), ov[1] = sqrt(1 - z * z) * sin(ph), ov[2] = z;
            tu_add(&em, gn_interp_eval(ip, i, ov), two(&pa, &pb, i, ov));
        }
    const double tu[] = {7.5, 22.5, 37.5, 52.5};
    for (int k = 0; k < 4; k++) /* not measured, at other azimuths */
        for (int j = 0; j < 800; j++) {
            double i[3], ov[3];
            gn_dir_from_pab(tu[k], 40.0 * k, i);
            double z = cos(85 * M_PI / 180) + (1 - cos(85 * M_PI / 180)) * tu_u01(&s);
            double ph = 2 * M_PI * tu_u01(&s);
            ov[0] = sqrt(1 - z * z) * cos(ph), ov[1] = sqrt(1 - z * z) * sin(ph), ov[2] = z;
            tu_add(&eu, gn_interp_eval(ip, i, ov), two(&pa, &pb, i, ov));
        }
    fprintf(stderr, "two lobes: measured rel %.4f log %.4f | unmeasured rel %.4f log %.4f\n",
            tu_rel(&em), tu_log(&em), tu_rel(&eu), tu_log(&eu));
    CHECK(tu_rel(&em) <= 0.10);
    CHECK(tu_rel(&eu) <= 0.15);
    for (int k = 0; k < 5; k++) {
        double i[3], R, T, Ra, Ta, Rb, Tb;
        gn_dir_from_pab(th[k], 0, i);
        gn_interp_albedo(ip, i, &R, &T);
        CHECK(gn_walter_albedo(&ma, i, 64, &Ra, &Ta) == 0 &&
              gn_walter_albedo(&mb, i, 64, &Rb, &Tb) == 0);
        fprintf(stderr, "albedo θi %4.1f: R %.4f / %.4f\n", th[k], R, Ra + Rb);
        CHECK_NEAR(R, Ra + Rb, 0.03, 0);
    }
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_interp_twolobe");
}
