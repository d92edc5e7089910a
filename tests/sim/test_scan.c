/* test_scan.c — scan patterns on the default instrument: the standard scan's size, every
 * waypoint reachable and on the requested side, nothing inside the shadow cone (checked
 * with vector maths written here, not the reach code), head velocity limits respected,
 * ordering deterministic and never slower than the literal order, move times equal to
 * the closed-form trapezoid. */
#include "check.h"
#include "sim.h"

#include <math.h>
#include <string.h>

#define DEG (M_PI / 180.0)

static void vec(double th, double ph, double v[3])
{
    v[0] = sin(th * DEG) * cos(ph * DEG), v[1] = sin(th * DEG) * sin(ph * DEG), v[2] = cos(th * DEG);
}

/* Independent trapezoid: accelerate to v, cruise, decelerate; triangle if too short. */
static double trap(double d, double v, double a)
{
    d = fabs(d);
    if (d == 0)
        return 0;
    double d_acc = v * v / a; /* distance to reach v and stop again */
    return d < d_acc ? 2 * sqrt(d / a) : 2 * v / a + (d - d_acc) / v;
}

int main(void)
{
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    gn_scan_cfg sc;
    gn_scan_cfg_default(&sc);
    gn_err e;
    gn_err_clear(&e);

    size_t total = 0;
    const double incid[][2] = {{30, 0}, {0, 0}, {60, 45}, {150, 10}};
    for (int q = 0; q < 4; q++) {
        for (int h = 0; h < 2; h++) {
            int hemi = h ? 't' : 'r';
            gn_scan s;
            CHECK(gn_scan_build(&s, &sc, &cfg.model, incid[q][0], incid[q][1], hemi, &e) == 0);
            if (q == 0)
                total += s.nway;
            double in[3];
            vec(incid[q][0], incid[q][1], in);
            int front_in = incid[q][0] <= 90;
            int front_out = hemi == 'r' ? front_in : !front_in;
            size_t bad_reach = 0, bad_side = 0, in_cone = 0, grazing = 0, too_fast = 0;
            for (size_t k = 0; k < s.nway; k++) {
                gn_angles a;
                gn_geom_to_sample(s.way[k], &a);
                if (gn_reach(&cfg.model.reach, s.way[k]) != GN_REACH_OK)
                    bad_reach++;
                if ((a.theta_o <= 90) != front_out)
                    bad_side++;
                double o[3];
                vec(a.theta_o, a.phi_o, o);
                double c = in[0] * o[0] + in[1] * o[1] + in[2] * o[2];
                if (acos(fmin(1, c)) / DEG < cfg.model.reach.shadow_cone - 1e-9)
                    in_cone++;
                if (fabs(cos(a.theta_o * DEG)) < cos(cfg.model.reach.max_theta_o * DEG) - 1e-12)
                    grazing++;
                CHECK_NEAR(s.way[k][GN_AX_SAMPLE_THETA], incid[q][0], 0, 1e-12);
            }
            for (size_t t = 0; t < s.ntrack; t++) {
                const gn_scan_track *tr = &s.track[t];
                CHECK(tr->n >= 1 && tr->dt >= 1.0 / sc.rate_hz - 1e-15);
                for (size_t k = tr->first + 1; k < tr->first + tr->n; k++)
                    for (int ax = GN_AX_DET1; ax <= GN_AX_DET2; ax++)
                        if (fabs(s.way[k][ax] - s.way[k - 1][ax]) / tr->dt >
                            cfg.model.axis[ax].vmax * (1 + 1e-9))
                            too_fast++;
            }
            CHECK_MSG(bad_reach == 0, "%zu unreachable waypoints", bad_reach);
            CHECK_MSG(bad_side == 0, "%zu waypoints on the wrong side", bad_side);
            CHECK_MSG(in_cone == 0, "%zu waypoints in the shadow cone", in_cone);
            CHECK(grazing == 0);
            CHECK(too_fast == 0);
            if (hemi == 'r' && q != 3)
                /* The default source-optics zone encloses the cone: either code counts. */
                CHECK_MSG(s.skipped[GN_REACH_SHADOW] + s.skipped[GN_REACH_ZONE] > 0, "incident %g,%g: no shadowed point",
                          incid[q][0], incid[q][1]);
            if (hemi == 't' && q != 3)
                CHECK(s.skipped[GN_REACH_SHADOW] == 0);

            /* Ordering: deterministic, and no slower than the literal order. */
            double start[4] = {incid[q][0], incid[q][1], 180, 0};
            double t_lit = gn_scan_duration(&s, cfg.model.axis, start);
            gn_scan s2;
            CHECK(gn_scan_build(&s2, &sc, &cfg.model, incid[q][0], incid[q][1], hemi, &e) == 0);
            CHECK(gn_scan_order(&s, cfg.model.axis, start, &e) == 0);
            CHECK(gn_scan_order(&s2, cfg.model.axis, start, &e) == 0);
            double t_opt = gn_scan_duration(&s, cfg.model.axis, start);
            CHECK_MSG(t_opt <= t_lit + 1e-9, "ordered %.1f s vs literal %.1f s", t_opt, t_lit);
            if (q == 0)
                CHECK(t_opt < t_lit);
            CHECK(s.nway == s2.nway && memcmp(s.way, s2.way, s.nway * sizeof s.way[0]) == 0);
            int same = s.ntrack == s2.ntrack;
            for (size_t t = 0; same && t < s.ntrack; t++)
                same = s.track[t].first == s2.track[t].first && s.track[t].n == s2.track[t].n &&
                       s.track[t].dt == s2.track[t].dt && s.track[t].peak == s2.track[t].peak;
            CHECK(same);
            gn_scan_free(&s);
            gn_scan_free(&s2);
        }
    }
    /* "≈120 k points per incident direction" (both hemispheres, tracks + peak patches). */
    CHECK_MSG(total > 90000 && total < 160000, "standard scan has %zu waypoints", total);
    fprintf(stderr, "standard scan at 30,0: %zu waypoints (r+t)\n", total);

    /* Move time = slowest axis, closed-form trapezoid plus settle. */
    double a[4] = {0, 0, 100, 0}, b[4] = {10, 0, 101, -40};
    double want = 0;
    for (int k = 0; k < 4; k++) {
        double d = b[k] - a[k];
        double t = d == 0 ? 0 : trap(d, cfg.model.axis[k].vmax, cfg.model.axis[k].amax) + cfg.model.axis[k].settle;
        want = fmax(want, t);
    }
    CHECK_NEAR(gn_scan_move_time(cfg.model.axis, a, b), want, 1e-12, 0);

    /* Bad arguments are refused with a message. */
    gn_scan s;
    CHECK(gn_scan_build(&s, &sc, &cfg.model, 30, 0, 'x', &e) == GN_EINVAL);
    gn_err_clear(&e);
    CHECK(gn_scan_build(&s, &sc, &cfg.model, 190, 0, 'r', &e) == GN_ERANGE);
    return check_done("test_scan");
}
