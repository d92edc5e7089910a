/* modbus_axis_suite.h — the axis behaviour test run over TCP (test_modbus_tcp.c) and RTU
 * (test_modbus_rtu.c): home, move, limits, stop, soft limits, a profile, the controller's
 * fault latch; every position checked against the hub world's ground truth. */
#ifndef GN_MODBUS_AXIS_SUITE_H
#define GN_MODBUS_AXIS_SUITE_H

#include "modbus_fixture.h"

#include <math.h>

#define COUNT 1e-5 /* one count at the default 100000 counts/deg */

/* Move both axes, poll them in turn; 1 if a finished first, 2 if b, 0 on error. */
static int first_done(gn_dev *a, double ta, gn_dev *b, double tb)
{
    gn_err e;
    gn_err_clear(&e);
    if (gn_axis_move(a, ta, &e) || gn_axis_move(b, tb, &e)) {
        fprintf(stderr, "race: %s\n", e.msg);
        return 0;
    }
    int first = 0;
    gn_axis_status sa, sb;
    for (int k = 0; k < 5000; k++) {
        gn_err_clear(&e);
        if (gn_axis_status_get(a, &sa, &e) || gn_axis_status_get(b, &sb, &e))
            return 0;
        int da = !(sa.flags & GN_AXIS_MOVING), db = !(sb.flags & GN_AXIS_MOVING);
        if (!first && da && !db)
            first = 1;
        if (!first && db && !da)
            first = 2;
        if (da && db)
            return first;
        nap_ms(1);
    }
    return 0;
}

static void suite(int rtu)
{
    fx f;
    fx_open(&f);
    char w1[256], w2[256];
    gn_wire_modbus *s1 = fx_server(&f, rtu, "det_axis1", w1, sizeof w1);
    gn_wire_modbus *s2 = fx_server(&f, rtu, "det_axis2", w2, sizeof w2);
    gn_dev a1, a2;
    gn_err e;
    const gn_dev_opt o1[] = {{"soft_lo", "10"}, {"soft_hi", "300"}, {"retries", "2"}};
    CHECK_MSG(fx_client(&f, &a1, rtu, "det_axis1", w1, o1, 3, &e) == 0, "%s", e.msg);
    CHECK_MSG(fx_client(&f, &a2, rtu, "det_axis2", w2, NULL, 0, &e) == 0, "%s", e.msg);
    if (!a1.drv || !a2.drv)
        exit(check_done("modbus axis"));

    /* Home: HOMED, at the sim's home position (det_axis1 180, det_axis2 0). */
    gn_axis_status st;
    gn_err_clear(&e);
    CHECK_MSG(gn_axis_home(&a1, &e) == 0 && gn_axis_home(&a2, &e) == 0, "%s", e.msg);
    CHECK(fx_wait_idle(&a1, &st) == 0);
    CHECK(st.flags & GN_AXIS_HOMED);
    CHECK(isnan(st.done_at));
    CHECK_NEAR(st.position, truth(&f, GN_AX_DET1), 0, COUNT);
    CHECK_NEAR(st.position, 180, 0, COUNT);
    CHECK(fx_wait_idle(&a2, &st) == 0);
    CHECK(st.flags & GN_AXIS_HOMED);

    /* Point to point. */
    gn_err_clear(&e);
    CHECK_MSG(gn_axis_move(&a1, 200.5, &e) == 0, "%s", e.msg);
    CHECK(fx_wait_idle(&a1, &st) == 0);
    CHECK_NEAR(st.position, truth(&f, GN_AX_DET1), 0, COUNT);
    CHECK_NEAR(truth(&f, GN_AX_DET1), 200.5, 0, COUNT);
    CHECK(st.flags == GN_AXIS_HOMED);

    /* Limits decide which of two equal 30° moves ends first. */
    gn_err_clear(&e);
    CHECK_MSG(gn_axis_set_limits(&a1, 20, 200, &e) == 0, "%s", e.msg);
    CHECK_MSG(gn_axis_set_limits(&a2, 200, 2000, &e) == 0, "%s", e.msg);
    CHECK(first_done(&a1, 230.5, &a2, 30) == 2);
    CHECK_NEAR(truth(&f, GN_AX_DET1), 230.5, 0, COUNT);
    CHECK_NEAR(truth(&f, GN_AX_DET2), 30, 0, COUNT);
    gn_err_clear(&e);
    CHECK_MSG(gn_axis_set_limits(&a1, 200, 2000, &e) == 0, "%s", e.msg);
    CHECK_MSG(gn_axis_set_limits(&a2, 20, 200, &e) == 0, "%s", e.msg);
    CHECK(first_done(&a1, 200.5, &a2, 0) == 1);

    /* Stop halfway: at rest strictly between start and target, where the world says. */
    gn_err_clear(&e);
    CHECK_MSG(gn_axis_set_limits(&a1, 20, 200, &e) == 0, "%s", e.msg);
    CHECK_MSG(gn_axis_move(&a1, 290, &e) == 0, "%s", e.msg);
    int seen = 0;
    for (int k = 0; k < 2000 && !seen; k++) {
        gn_err_clear(&e);
        CHECK(gn_axis_status_get(&a1, &st, &e) == 0);
        seen = (st.flags & GN_AXIS_MOVING) && st.position > 201;
        nap_ms(1);
    }
    CHECK(seen);
    gn_err_clear(&e);
    CHECK_MSG(gn_axis_stop(&a1, &e) == 0, "%s", e.msg);
    CHECK(fx_wait_idle(&a1, &st) == 0);
    CHECK(st.position > 201 && st.position < 289);
    CHECK_NEAR(st.position, truth(&f, GN_AX_DET1), 0, COUNT);
    double here = truth(&f, GN_AX_DET1);

    /* Soft limits refuse before any bus traffic. */
    unsigned long r0 = gn_wire_modbus_requests(s1);
    gn_err_clear(&e);
    CHECK(gn_axis_move(&a1, 310, &e) == GN_ERANGE);
    CHECK(strstr(e.msg, "soft_hi") && strstr(e.msg, "det_axis1"));
    gn_err_clear(&e);
    CHECK(gn_axis_move(&a1, 5, &e) == GN_ERANGE);
    CHECK(gn_wire_modbus_requests(s1) == r0);
    CHECK_NEAR(truth(&f, GN_AX_DET1), here, 0, 1e-12);

    /* A profile: 41 points, up 10° and back down, 0.05 s apart (10 deg/s < vmax 20). The
     * world's truth runs through the test's own points, in order, from a start after the
     * command was given and no later than the requested delay. */
    enum { NP = 41 };
    double p[NP];
    for (int k = 0; k < NP; k++)
        p[k] = here + 0.5 * (k <= 20 ? k : 40 - k);
    double dt = 0.05;
    double hub0 = gn_clock_now(f.hub_clk);
    gn_err_clear(&e);
    r0 = gn_wire_modbus_requests(s1);
    CHECK_MSG(gn_axis_move_profile(&a1, gn_clock_now(f.cli_clk) + 0.2, dt, p, NP, &e) == 0, "%s",
              e.msg);
    /* 1 chunk of points, dt, n, delay+command: 4 requests. */
    CHECK(gn_wire_modbus_requests(s1) - r0 == 4);
    /* The server acts on a command after replying to it; once it has answered the next
     * request, the command has reached the world. */
    gn_err_clear(&e);
    CHECK(gn_axis_status_get(&a1, &st, &e) == 0);
    double hub1 = gn_clock_now(f.hub_clk);
    gn_wire_lock(f.w);
    gn_sim_world *world = gn_wire_world(f.w);
    double lo = hub0, hi = hub1 + 0.2 + 1e-6;
    CHECK(gn_sim_axis_position(world, GN_AX_DET1, lo) == here);
    CHECK(gn_sim_axis_position(world, GN_AX_DET1, hi + dt) != here);
    for (int k = 0; k < 60; k++) { /* the last time the axis is still at `here` */
        double m = 0.5 * (lo + hi);
        if (gn_sim_axis_position(world, GN_AX_DET1, m) == here)
            lo = m;
        else
            hi = m;
    }
    double t0 = lo;
    CHECK(t0 >= hub0 && t0 <= hub1 + 0.2 + 1e-6);
    double worst = 0;
    for (int k = 0; k + 1 < NP; k++)
        for (int j = 0; j < 4; j++) {
            double u = j / 4.0, want = p[k] + u * (p[k + 1] - p[k]);
            double got = gn_sim_axis_position(world, GN_AX_DET1, t0 + (k + u) * dt);
            worst = fmax(worst, fabs(got - want));
        }
    gn_wire_unlock(f.w);
    CHECK_MSG(worst <= COUNT, "profile deviates %g deg from its points", worst);
    /* Mid-profile polls: each reported position is the world's at some time of the poll. */
    int mid = 0;
    for (int k = 0; k < 3000; k++) {
        double b = gn_clock_now(f.hub_clk);
        gn_err_clear(&e);
        CHECK(gn_axis_status_get(&a1, &st, &e) == 0);
        double a = gn_clock_now(f.hub_clk);
        if (!(st.flags & GN_AXIS_MOVING) && a > t0 + NP * dt)
            break;
        if (a < t0 || b > t0 + (NP - 1) * dt)
            continue;
        double mn = INFINITY, mx = -INFINITY;
        gn_wire_lock(f.w);
        for (int j = 0; j <= 8; j++) {
            double x = gn_sim_axis_position(world, GN_AX_DET1, b + (a - b) * j / 8.0);
            mn = fmin(mn, x), mx = fmax(mx, x);
        }
        gn_wire_unlock(f.w);
        CHECK_MSG(st.position >= mn - COUNT && st.position <= mx + COUNT,
                  "mid-profile %g not in [%g, %g]", st.position, mn, mx);
        mid++;
        nap_ms(3);
    }
    CHECK(mid >= 3);
    CHECK(fx_wait_idle(&a1, &st) == 0);
    CHECK_NEAR(st.position, p[NP - 1], 0, COUNT);

    /* A profile longer than the controller's buffer: refused, nothing sent. */
    static double big[2049];
    for (int k = 0; k < 2049; k++)
        big[k] = here;
    r0 = gn_wire_modbus_requests(s1);
    gn_err_clear(&e);
    CHECK(gn_axis_move_profile(&a1, gn_clock_now(f.cli_clk) + 1, 0.01, big, 2049, &e) == GN_ERANGE);
    CHECK(strstr(e.msg, "profile_cap = 2048") != NULL);
    /* A start more than one dt in the past: refused, nothing sent. */
    gn_err_clear(&e);
    CHECK(gn_axis_move_profile(&a1, gn_clock_now(f.cli_clk) - 1, 0.05, big, 10, &e) == GN_EINVAL);
    CHECK(strstr(e.msg, "in the past") != NULL);
    CHECK(gn_wire_modbus_requests(s1) == r0);

    /* The controller refuses a move beyond the sim's soft limit (det_axis2 ±90°; the client
     * has no soft limits): the fault bit and code 2 (range) appear in the status, and the
     * next move names the code until a homing run. */
    gn_err_clear(&e);
    CHECK_MSG(gn_axis_move(&a2, 95, &e) == 0, "%s", e.msg);
    CHECK(fx_wait_idle(&a2, &st) == 0);
    CHECK(st.flags & GN_AXIS_FAULT);
    CHECK_NEAR(truth(&f, GN_AX_DET2), 0, 0, COUNT);
    gn_err_clear(&e);
    CHECK(gn_axis_move(&a2, 10, &e) == GN_ESTATE);
    CHECK_MSG(strstr(e.msg, "controller fault code 2") != NULL, "%s", e.msg);
    gn_err_clear(&e);
    CHECK_MSG(gn_axis_home(&a2, &e) == 0, "%s", e.msg);
    CHECK(fx_wait_idle(&a2, &st) == 0);
    CHECK(!(st.flags & GN_AXIS_FAULT) && (st.flags & GN_AXIS_HOMED));
    gn_err_clear(&e);
    CHECK_MSG(gn_axis_move(&a2, 10, &e) == 0, "%s", e.msg);
    CHECK(fx_wait_idle(&a2, &st) == 0);
    CHECK_NEAR(truth(&f, GN_AX_DET2), 10, 0, COUNT);

    gn_dev_close(&a1);
    gn_dev_close(&a2);
    gn_wire_modbus_stop(s1);
    gn_wire_modbus_stop(s2);
    fx_close(&f);
}

#endif
