/* test_interp_tedge.c — transmission where the BTDF stops at a cone. The Walter BTDF of
 * the demo sample (η 1.5, α_t 0.15) at θi 75° is ≈ 0.8 sr⁻¹ out to an exit angle of 80.6°
 * on the refracted side of the plane and exactly 0 past it. The support (lobes.c) ends the
 * interpolant there; the zeros just inside its radius, with the tail weights, used to
 * outweigh the signal beside them, and the lobes that carry the last measured values were
 * set to 0: on the demo capture the interpolant read 0.05–0.16 at exit 70–80° against the
 * model's 0.78–0.86. Checked against the long-double reference on a synthetic set (θi 45,
 * 60, 75°; 1 % noise + 1e-5 sr⁻¹):
 *  - in the plane, exit 66–80° on the refracted side: the interpolant within a factor
 *    1.6 of the reference at every angle, and their mean ratio within 25 %;
 *  - past the cone (exit 83–85°, the reference 0): the interpolant below 2 % of its value
 *    at 78°. */
#include "check.h"
#include "interp_tu.h"

#define DEG (M_PI / 180)

int main(void)
{
    gn_walter_params p = {
        GN_MODEL_WALTER, 0.02, 0.9, 0.04, 0.08, 0.08, 0.08, 0.85, 0.04, 0.15, 1, 1.5, 0};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    const double th[] = {45, 60, 75};
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_synth_spec sp = {th, NULL, 3, 20000, 12000, 12, 6.5, 85, 0.01, 1e-5, 0, 5};
    CHECK(gn_fit_synth(&d, &m, &sp, &e) == 0 && gn_fit_data_weights(&d, 8, &e) == 0);
    gn_interp *ip = tu_build(&d, NULL);
    if (!ip) {
        gn_fit_data_free(&d);
        return check_done("test_interp_tedge");
    }
    double i[3];
    gn_dir_from_pab(75, 0, i);
    double lr = 0, f78 = 0;
    int nr = 0;
    for (double x = 66; x <= 80.01; x += 2) { /* exit angle on the refracted side */
        double t = (180 - x) * DEG, ov[3] = {-sin(t), 0, cos(t)};
        double f = gn_interp_eval(ip, i, ov), g = (double)ref_f(&p, i, ov);
        fprintf(stderr, "θi 75°, exit %.0f°: interpolant %.4f reference %.4f\n", x, f, g);
        CHECK_MSG(g > 0.3 && f > g / 1.6 && f < 1.6 * g, "exit %.0f°: %g against %g", x, f, g);
        if (f > 0 && g > 0)
            lr += log(f / g), nr++;
        if (x > 77.99 && x < 78.01)
            f78 = f;
    }
    double mr = nr ? exp(lr / nr) : 0;
    fprintf(stderr, "mean ratio %.3f\n", mr);
    CHECK_NEAR(mr, 1, 0.25, 0);
    for (double x = 83; x <= 85.01; x += 1) {
        double t = (180 - x) * DEG, ov[3] = {-sin(t), 0, cos(t)};
        double f = gn_interp_eval(ip, i, ov), g = (double)ref_f(&p, i, ov);
        fprintf(stderr, "θi 75°, exit %.0f°: interpolant %.4g reference %.4g\n", x, f, g);
        CHECK(g == 0);
        CHECK_MSG(f <= 0.02 * f78, "exit %.0f°: %g, at 78° %g", x, f, f78);
    }
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_interp_tedge");
}
