/* test_sim_axis.c — sim-axis kinematics against an independently written closed-form
 * trapezoid/triangle at many times (positions, velocities, done_at, MOVING during the
 * settle), homing (required, its timing), soft-limit refusal, hard limit switches, stop,
 * set_limits, and PVT profiles accepted and refused. */
#include "simtest.h"

/* Distance covered τ after the start of a rest-to-rest move of length dist. */
static double ref_pos(double tau, double dist, double v, double a, double *vel, double *T)
{
    double ta, tc, vp;
    if (dist >= v * v / a) {
        ta = v / a;
        vp = v;
        tc = dist / v - v / a;
    } else {
        ta = sqrt(dist / a);
        vp = a * ta;
        tc = 0;
    }
    *T = 2 * ta + tc;
    if (tau <= 0) {
        *vel = 0;
        return 0;
    }
    if (tau < ta) {
        *vel = a * tau;
        return 0.5 * a * tau * tau;
    }
    if (tau < ta + tc) {
        *vel = vp;
        return 0.5 * a * ta * ta + vp * (tau - ta);
    }
    if (tau < *T) {
        *vel = a * (*T - tau);
        return dist - 0.5 * a * (*T - tau) * (*T - tau);
    }
    *vel = 0;
    return dist;
}

/* Move role from its position to target; compare 2000 times against ref_pos, then follow
 * the clock through the move with status. */
static void check_move(simtest *s, int role, double target, int expect_triangle)
{
    const gn_axis_model *c = &gn_sim_world_config(s->w)->model.axis[role];
    gn_err e;
    gn_err_clear(&e);
    double t0 = gn_clock_now(s->clk), p0 = gn_sim_axis_position(s->w, role, t0);
    double dist = fabs(target - p0), sg = target >= p0 ? 1 : -1, T, vel;
    ref_pos(0, dist, c->vmax, c->amax, &vel, &T);
    CHECK_MSG((dist < c->vmax * c->vmax / c->amax) == expect_triangle, "%s to %g",
              gn_axis_names[role], target);
    CHECK(gn_axis_move(&s->ax[role], target, &e) == 0);
    CHECK_MSG(e.code == 0, "%s", e.msg);
    double worst = 0, worst_v = 0;
    for (int k = -10; k <= 2010; k++) {
        double tau = T * k / 2000.0;
        double ref = p0 + sg * ref_pos(tau, dist, c->vmax, c->amax, &vel, &T);
        worst = fmax(worst, fabs(gn_sim_axis_position(s->w, role, t0 + tau) - ref));
        worst_v = fmax(worst_v, fabs(gn_sim_axis_velocity(s->w, role, t0 + tau) - sg * vel));
    }
    CHECK_MSG(worst < 1e-9, "%s: position error %g", gn_axis_names[role], worst);
    CHECK_MSG(worst_v < 1e-6, "%s: velocity error %g", gn_axis_names[role], worst_v);
    gn_axis_status st;
    CHECK(gn_axis_status_get(&s->ax[role], &st, &e) == 0);
    CHECK_NEAR(st.done_at, t0 + T + c->settle, 1e-12, 1e-12);
    CHECK(st.flags & GN_AXIS_MOVING);
    for (int k = 1; k <= 50; k++) { /* status on the clock */
        double tau = T * k / 50.0 - 1e-9;
        gn_clock_sleep_until(s->clk, t0 + tau);
        CHECK(gn_axis_status_get(&s->ax[role], &st, &e) == 0);
        double ref = p0 + sg * ref_pos(tau, dist, c->vmax, c->amax, &vel, &T);
        CHECK_NEAR(st.position, ref, 0, 1e-9);
        CHECK_NEAR(st.velocity, sg * vel, 0, 1e-6);
        CHECK(st.flags & GN_AXIS_MOVING);
    }
    gn_clock_sleep_until(s->clk, t0 + T + 0.5 * c->settle); /* settling: still MOVING */
    CHECK(gn_axis_status_get(&s->ax[role], &st, &e) == 0);
    CHECK(st.flags & GN_AXIS_MOVING);
    CHECK(st.position == target && st.velocity == 0);
    gn_clock_sleep_until(s->clk, st.done_at);
    CHECK(gn_axis_status_get(&s->ax[role], &st, &e) == 0);
    CHECK(!(st.flags & GN_AXIS_MOVING));
    CHECK(st.flags & GN_AXIS_HOMED);
}

static void test_profiles(void)
{
    simtest s;
    st_init(&s, NULL, 1);
    gn_err e;
    gn_err_clear(&e);
    double now = gn_clock_now(s.clk), t0 = now + 0.5, dt = 0.01, pos[101];
    for (int k = 0; k <= 100; k++)
        pos[k] = 180 + 1.0 * k; /* 100 deg/s */
    CHECK(gn_axis_move_profile(&s.ax[GN_AX_DET1], t0, dt, pos, 101, &e) == 0);
    CHECK_MSG(e.code == 0, "%s", e.msg);
    CHECK(gn_sim_axis_position(s.w, GN_AX_DET1, t0 - 0.2) == 180);
    for (int k = 0; k < 100; k++) {
        double t = t0 + k * dt + 0.25 * dt;
        CHECK_NEAR(gn_sim_axis_position(s.w, GN_AX_DET1, t), 180 + k + 0.25, 0, 1e-9);
        CHECK_NEAR(gn_sim_axis_velocity(s.w, GN_AX_DET1, t), 100, 1e-9, 0);
    }
    gn_axis_status st;
    gn_err_clear(&e);
    CHECK(gn_axis_move_profile(&s.ax[GN_AX_DET1], t0 + 2, dt, pos, 101, &e) == GN_ESTATE);
    gn_clock_sleep_until(s.clk, t0 + 100 * dt);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_DET1], &st, &e) == 0);
    CHECK(st.position == 280 && !(st.flags & GN_AXIS_MOVING));

    /* Refusals: too fast, wrong start, beyond the soft limit. */
    now = gn_clock_now(s.clk);
    double fast[3] = {280, 283, 286}; /* 300 deg/s */
    gn_err_clear(&e);
    CHECK(gn_axis_move_profile(&s.ax[GN_AX_DET1], now, dt, fast, 3, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "vmax") && contains(e.msg, "device det_axis1 (sim-axis)"), "%s",
              e.msg);
    double off[3] = {280.001, 281, 282};
    gn_err_clear(&e);
    CHECK(gn_axis_move_profile(&s.ax[GN_AX_DET1], now, dt, off, 3, &e) == GN_EINVAL);
    CHECK_MSG(contains(e.msg, "not at the position"), "%s", e.msg);
    double up[4] = {0, 30, 60, 91};
    gn_err_clear(&e);
    CHECK(gn_axis_move_profile(&s.ax[GN_AX_DET2], now, 0.5, up, 4, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "profile point 3") && contains(e.msg, "soft_hi = 90"), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_axis_move_profile(&s.ax[GN_AX_DET2], now - 1, 0.5, up, 3, &e) == GN_EINVAL);
    /* A contour through the source optics: the head axes' profiles are checked as a
     * pair, so the second one is refused naming the zone and the first is halted. */
    double into[5] = {280, 300, 320, 340, 356};
    double level[5];
    for (int k = 0; k < 5; k++)
        level[k] = gn_sim_axis_position(s.w, GN_AX_DET2, now);
    gn_err_clear(&e);
    CHECK(gn_axis_move_profile(&s.ax[GN_AX_DET1], now, 0.2, into, 5, &e) == 0);
    CHECK(gn_axis_move_profile(&s.ax[GN_AX_DET2], now, 0.2, level, 5, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "'source_optics'"), "%s", e.msg);
    CHECK(gn_sim_axis_position(s.w, GN_AX_DET1, now + 5) == 280);
    st_free(&s);
}

static void test_limits_and_stop(void)
{
    simtest s;
    st_init(&s, NULL, 0);
    gn_err e;
    gn_axis_status st;
    /* Homing required; homing time = travel + home_time + settle. */
    gn_err_clear(&e);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET1], 200, &e) == GN_ESTATE);
    CHECK_MSG(contains(e.msg, "device det_axis1 (sim-axis): move_abs: not homed"), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_DET1], &st, &e) == 0);
    CHECK(!(st.flags & GN_AXIS_HOMED));
    double t0 = gn_clock_now(s.clk);
    CHECK(gn_axis_home(&s.ax[GN_AX_DET1], &e) == 0);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_DET1], &st, &e) == 0);
    const gn_axis_model *c1 = &gn_sim_world_config(s.w)->model.axis[GN_AX_DET1];
    CHECK_NEAR(st.done_at, t0 + c1->home_time + c1->settle, 1e-12, 0); /* already at home */
    gn_clock_sleep_until(s.clk, st.done_at - 1e-6);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_DET1], &st, &e) == 0);
    CHECK((st.flags & (GN_AXIS_HOMED | GN_AXIS_MOVING)) == GN_AXIS_MOVING);
    gn_clock_sleep_until(s.clk, st.done_at);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_DET1], &st, &e) == 0);
    CHECK((st.flags & (GN_AXIS_HOMED | GN_AXIS_MOVING)) == GN_AXIS_HOMED);
    CHECK(e.code == 0);
    st_free(&s);

    /* Homing from elsewhere travels home first: sample_phi starts at 45. */
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    cfg.model.axis[GN_AX_SAMPLE_PHI].start_pos = 45;
    st_init(&s, &cfg, 0);
    gn_err_clear(&e);
    t0 = gn_clock_now(s.clk);
    CHECK(gn_axis_home(&s.ax[GN_AX_SAMPLE_PHI], &e) == 0);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_SAMPLE_PHI], &st, &e) == 0);
    /* 45° at 30 deg/s, 60 deg/s²: 45/30 + 30/60 = 2 s of travel. */
    CHECK_NEAR(st.done_at, t0 + 2 + 10 + 2, 1e-12, 0);
    CHECK_NEAR(gn_sim_axis_position(s.w, GN_AX_SAMPLE_PHI, t0 + 1), 45 - 22.5, 0, 1e-9);
    gn_clock_sleep_until(s.clk, st.done_at);

    /* Soft limits refuse and leave the axis where it is. */
    for (int k = 0; k < GN_NAXES; k++)
        if (k != GN_AX_SAMPLE_PHI)
            CHECK(gn_axis_home(&s.ax[k], &e) == 0);
    gn_clock_sleep_until(s.clk, gn_clock_now(s.clk) + 20);
    gn_err_clear(&e);
    CHECK(gn_axis_move(&s.ax[GN_AX_SAMPLE_THETA], 190, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "sample_theta (sim-axis): move_abs: target 190") &&
                  contains(e.msg, "soft_hi = 180"),
              "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET2], -91, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "soft_lo = -90"), "%s", e.msg);
    CHECK(gn_sim_axis_position(s.w, GN_AX_DET2, gn_clock_now(s.clk) + 1) == 0);

    /* Collisions: through the source optics (either side of the wrap) and the column. */
    gn_err_clear(&e);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET1], 5, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "collision zone 'source_optics'") &&
                  in_range(num_after(e.msg, "det_axis1 = "), 4.8, 5.0),
              "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET1], 355, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "'source_optics'") &&
                  in_range(num_after(e.msg, "det_axis1 = "), 355, 355.2),
              "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET2], -85, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "sample-support column"), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(st_move_wait(&s, GN_AX_DET2, 30, &e) == 0); /* above the optics: free */
    CHECK(st_move_wait(&s, GN_AX_DET1, 355, &e) == 0);
    CHECK_MSG(e.code == 0, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET2], 0, &e) == GN_ERANGE); /* down into the optics */
    CHECK_MSG(contains(e.msg, "'source_optics'") &&
                  in_range(num_after(e.msg, "det_axis2 = "), 4.8, 5),
              "%s", e.msg);
    gn_err_clear(&e);
    CHECK(st_move_wait(&s, GN_AX_DET1, 180, &e) == 0);
    CHECK(st_move_wait(&s, GN_AX_DET2, 0, &e) == 0);

    /* Stop in the cruise: decelerate at amax from 200 deg/s: 10° further in 0.1 s. */
    t0 = gn_clock_now(s.clk);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET1], 300, &e) == 0);
    gn_clock_sleep_until(s.clk, t0 + 0.3);
    double p_stop = gn_sim_axis_position(s.w, GN_AX_DET1, t0 + 0.3);
    CHECK_NEAR(p_stop, 180 + 10 + 200 * 0.2, 0, 1e-9);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET1], 200, &e) == GN_ESTATE); /* still moving */
    gn_err_clear(&e);
    CHECK(gn_axis_stop(&s.ax[GN_AX_DET1], &e) == 0);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_DET1], &st, &e) == 0);
    CHECK_NEAR(st.done_at, t0 + 0.4, 1e-12, 1e-12);
    CHECK_NEAR(gn_sim_axis_position(s.w, GN_AX_DET1, t0 + 0.35),
               p_stop + 200 * 0.05 - 0.5 * 2000 * 0.05 * 0.05, 0, 1e-9);
    gn_clock_sleep_until(s.clk, t0 + 0.4);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_DET1], &st, &e) == 0);
    CHECK_NEAR(st.position, p_stop + 10, 0, 1e-9);
    CHECK(!(st.flags & GN_AXIS_MOVING) && st.velocity == 0);
    CHECK(gn_axis_stop(&s.ax[GN_AX_DET1], &e) == 0); /* stop at rest is harmless */

    /* set_limits: slower moves, refused above the drive's maximum. */
    CHECK(gn_axis_set_limits(&s.ax[GN_AX_DET1], 100, 1000, &e) == 0);
    gn_err_clear(&e);
    CHECK(gn_axis_set_limits(&s.ax[GN_AX_DET1], 300, 1000, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "vmax 300"), "%s", e.msg);
    gn_err_clear(&e);
    t0 = gn_clock_now(s.clk);
    double p0 = gn_sim_axis_position(s.w, GN_AX_DET1, t0);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET1], p0 + 100, &e) == 0);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_DET1], &st, &e) == 0);
    CHECK_NEAR(st.done_at, t0 + 100.0 / 100 + 100.0 / 1000 + 0.05, 1e-12, 1e-12);
    gn_clock_sleep_until(s.clk, st.done_at);
    st_free(&s);
}

static void test_hard_limit(void)
{
    simtest s;
    st_init(&s, NULL, 1);
    gn_dev_close(&s.ax[GN_AX_SAMPLE_PHI]); /* reopen with soft limits past the switch */
    st_open(&s, &s.ax[GN_AX_SAMPLE_PHI], GN_DEV_AXIS, "phi", "sim-axis",
            (const char *const[]){"role=sample_phi", "soft_hi=400", "hard_hi=370", NULL});
    gn_err e;
    gn_err_clear(&e);
    gn_axis_status st;
    CHECK(gn_axis_status_get(&s.ax[GN_AX_SAMPLE_PHI], &st, &e) == 0);
    CHECK(st.flags & GN_AXIS_HOMED); /* the axis kept its homing across the reopen */
    double t0 = gn_clock_now(s.clk);
    CHECK(gn_axis_move(&s.ax[GN_AX_SAMPLE_PHI], 390, &e) == 0);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_SAMPLE_PHI], &st, &e) == 0);
    double t_hit = t0 + 0.5 + (370 - 7.5) / 30; /* reaches 370 in the cruise */
    CHECK_NEAR(st.done_at, t_hit, 1e-12, 1e-9);
    gn_clock_sleep_until(s.clk, t_hit + 1);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_SAMPLE_PHI], &st, &e) == 0);
    CHECK(st.position == 370 && st.velocity == 0);
    CHECK((st.flags & (GN_AXIS_LIMIT_HIGH | GN_AXIS_MOVING)) == GN_AXIS_LIMIT_HIGH);
    gn_err_clear(&e);
    CHECK(gn_axis_move(&s.ax[GN_AX_SAMPLE_PHI], 380, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "high limit switch"), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(st_move_wait(&s, GN_AX_SAMPLE_PHI, 300, &e) == 0);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_SAMPLE_PHI], &st, &e) == 0);
    CHECK(st.position == 300 && !(st.flags & GN_AXIS_LIMIT_HIGH));
    st_free(&s);
}

int main(void)
{
    simtest s;
    st_init(&s, NULL, 1);
    check_move(&s, GN_AX_DET1, 300, 0);        /* 120°: trapezoid, T = 0.7 s */
    check_move(&s, GN_AX_DET1, 305, 1);        /* 5°: triangle */
    check_move(&s, GN_AX_DET2, -40, 0);        /* downward */
    check_move(&s, GN_AX_DET2, -40 + 1e-3, 1); /* tiny */
    check_move(&s, GN_AX_SAMPLE_THETA, 45, 0); /* slow axis, long settle */
    check_move(&s, GN_AX_SAMPLE_PHI, -12.5, 1);
    check_move(&s, GN_AX_SAMPLE_PHI, 350, 0);
    st_free(&s);
    test_limits_and_stop();
    test_hard_limit();
    test_profiles();
    return check_done("test_sim_axis");
}
