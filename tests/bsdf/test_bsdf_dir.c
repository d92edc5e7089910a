/* test_bsdf_dir.c — direction and angle conventions: pab-opto degrees ↔ unit vectors
 * (exact at the axes, θ > 90 on the back), round trips, the RADIANCE frame rotation
 * φ_radiance = φ + 90° − upphi, and the rf/rb/tf/tb naming with its XML reversal. */
#include "bsdf.h"
#include "check.h"

#include <string.h>

static double len(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

int main(void)
{
    double v[3], t, p;

    /* exact axes */
    gn_dir_from_pab(0, 0, v);
    CHECK(v[0] == 0 && v[1] == 0 && v[2] == 1);
    gn_dir_from_pab(180, 0, v);
    CHECK(v[0] == 0 && v[1] == 0 && v[2] == -1);
    gn_dir_from_pab(90, 0, v);
    CHECK(v[0] == 1 && v[1] == 0 && v[2] == 0 && !signbit(v[2]));
    gn_dir_from_pab(90, 90, v);
    CHECK(v[0] == 0 && v[1] == 1 && v[2] == 0);
    gn_dir_from_pab(90, 180, v);
    CHECK(v[0] == -1 && v[1] == 0);
    gn_dir_from_pab(90, 270, v);
    CHECK(v[0] == 0 && v[1] == -1);
    gn_dir_from_pab(90, -90, v);
    CHECK(v[0] == 0 && v[1] == -1);
    gn_dir_from_pab(45, 450, v); /* φ wraps */
    CHECK_NEAR(v[1], sqrt(0.5), 1e-15, 0);
    CHECK(v[0] == 0);

    /* θ > 90 is the back side; φ keeps its meaning (seen from the front) */
    gn_dir_from_pab(170, 30, v);
    CHECK(v[2] < 0);
    CHECK_NEAR(atan2(v[1], v[0]) * 180 / M_PI, 30, 1e-13, 0);
    CHECK_NEAR(v[2], cos(170 * M_PI / 180), 1e-15, 0);

    /* round trips over a grid, unit length */
    double worst = 0;
    for (int a = 0; a <= 180; a += 3)
        for (int b = 0; b < 360; b += 7) {
            double th = a + 0.123 * (a > 0 && a < 180), ph = b + 0.456;
            gn_dir_from_pab(th, ph, v);
            CHECK_NEAR(len(v), 1, 1e-15, 0);
            gn_dir_to_pab(v, &t, &p);
            double e = fabs(t - th) + fabs(p - ph);
            if (a == 0 || a == 180)
                e = fabs(t - th) + (p != 0); /* φ = 0 on the poles */
            if (e > worst)
                worst = e;
        }
    CHECK_MSG(worst < 1e-11, "round trip error %.3g deg", worst);
    double w[3] = { 0, -2, 0 };
    gn_dir_to_pab(w, &t, &p);
    CHECK(t == 90 && p == 270);

    /* RADIANCE frame */
    CHECK(gn_phi_pab_to_radiance(0, 0) == 90);
    CHECK(gn_phi_pab_to_radiance(350, 0) == 80);
    CHECK(gn_phi_pab_to_radiance(10, 90) == 10);
    CHECK(gn_phi_pab_to_radiance(0, 180) == 270);
    CHECK(gn_phi_radiance_to_pab(90, 0) == 0);
    CHECK(gn_phi_radiance_to_pab(gn_phi_pab_to_radiance(123.5, 37), 37) == 123.5);
    for (double up = 0; up < 360; up += 45)
        for (double ph = 0; ph < 360; ph += 30) {
            double a[3], b[3], c[3];
            gn_dir_from_pab(35, ph, a);
            gn_dir_pab_to_radiance(a, up, b);
            gn_dir_from_pab(35, gn_phi_pab_to_radiance(ph, up), c);
            CHECK_NEAR(b[0], c[0], 0, 1e-15);
            CHECK_NEAR(b[1], c[1], 0, 1e-15);
            CHECK(b[2] == a[2]);
            gn_dir_radiance_to_pab(b, up, c);
            CHECK_NEAR(c[0], a[0], 0, 1e-15);
            CHECK_NEAR(c[1], a[1], 0, 1e-15);
        }
    /* pab +x is RADIANCE +y ("up") for upphi 0 */
    double x[3] = { 1, 0, 0 }, r[3];
    gn_dir_pab_to_radiance(x, 0, r);
    CHECK(r[0] == 0 && r[1] == 1 && r[2] == 0);

    /* parts and names */
    double f[3] = { 0, 0, 1 }, bk[3] = { 0, 0, -1 };
    CHECK(gn_part_of(f, f) == GN_PART_RF);
    CHECK(gn_part_of(bk, bk) == GN_PART_RB);
    CHECK(gn_part_of(f, bk) == GN_PART_TF);
    CHECK(gn_part_of(bk, f) == GN_PART_TB);
    CHECK(strcmp(gn_part_name(GN_PART_TB), "tb") == 0);
    CHECK(strcmp(gn_part_xml_name(GN_PART_RF), "Reflection Back") == 0);
    CHECK(strcmp(gn_part_xml_name(GN_PART_RB), "Reflection Front") == 0);
    CHECK(strcmp(gn_part_xml_name(GN_PART_TF), "Transmission Back") == 0);
    CHECK(strcmp(gn_part_xml_name(GN_PART_TB), "Transmission Front") == 0);

    /* θ = 90 exactly: in the plane, value 0 */
    gn_walter_params pp = { .model = GN_MODEL_WALTER, .kd = 0.5, .ksr = 1, .f0r = 0.04,
                            .alpha_r = 0.1, .kst = 1, .f0t = 0.04, .alpha_t = 0.1,
                            .eta_i = 1, .eta_o = 1.5, .kdt = 0.1 };
    double i[3], o[3], val = -1;
    gn_dir_from_pab(90, 0, i);
    gn_dir_from_pab(30, 180, o);
    CHECK(gn_walter_eval(&pp, i, o, &val, NULL) == 0 && val == 0);
    return check_done("test_bsdf_dir");
}
