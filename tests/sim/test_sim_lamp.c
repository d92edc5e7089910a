/* test_sim_lamp.c — the sim-source lamp: warm-up curve and WARM flag timing, linear drift
 * with on-time, detector and monitor seeing the same lamp (their ratio constant within
 * noise while the output itself changes by 30×), the monitor's noise, standby, the power
 * range, switch-off, and the safe-state summary. */
#include "simtest.h"

static double ref_output(double t, double tau, double drift)
{
    return (1 - exp(-t / tau)) * (1 + drift * t / 3600);
}

int main(void)
{
    simtest s;
    st_init(&s, NULL, 1);
    const gn_sim_lamp_cfg *lc = &gn_sim_world_config(s.w)->lamp;
    const gn_lamp_model *lm = &gn_sim_world_config(s.w)->model.lamp;
    gn_err e;
    gn_err_clear(&e);
    CHECK(st_move_wait(&s, GN_AX_DET1, 30, &e) == 0);
    CHECK(gn_shutter_open(&s.sh, 1, &e) == 0);
    double t_on = gn_clock_now(s.clk);
    CHECK(gn_source_on(&s.src, 1, &e) == 0);
    for (int k = 0; k <= 100; k++) {
        double t = 72.0 * k * k;
        CHECK_NEAR(gn_sim_lamp_output(s.w, t_on + t),
                   ref_output(t, lm->warmup_tau, lc->drift_per_h), 1e-12, 1e-15);
    }
    /* WARM once within 0.5 %: t = tau · ln(1 / band) ≈ 1589 s. */
    double t_warm = lm->warmup_tau * log(1 / lm->warm_band);
    gn_source_status ss;
    gn_clock_sleep_until(s.clk, t_on + t_warm - 5);
    CHECK(gn_source_status_get(&s.src, &ss, &e) == 0);
    CHECK(ss.flags == GN_SOURCE_ON);
    CHECK_NEAR(ss.on_for, t_warm - 5, 1e-9, 0);
    gn_clock_sleep_until(s.clk, t_on + t_warm + 5);
    CHECK(gn_source_status_get(&s.src, &ss, &e) == 0);
    CHECK(ss.flags == (GN_SOURCE_ON | GN_SOURCE_WARM));
    CHECK_NEAR(ss.power, ref_output(t_warm + 5, lm->warmup_tau, lc->drift_per_h), 1e-12, 0);
    st_free(&s);

    /* Detector / monitor from a cold start through warm-up and hours of drift. */
    st_init(&s, NULL, 1);
    lc = &gn_sim_world_config(s.w)->lamp;
    lm = &gn_sim_world_config(s.w)->model.lamp;
    CHECK(st_move_wait(&s, GN_AX_DET1, 30, &e) == 0);
    CHECK(gn_shutter_open(&s.sh, 1, &e) == 0);
    gn_detector_cfg dc = {3, 0.1, 1000};
    CHECK(gn_detector_configure(&s.det, &dc, &e) == 0);
    t_on = gn_clock_now(s.clk);
    CHECK(gn_source_on(&s.src, 1, &e) == 0);
    const double times[] = {10, 60, 300, 1000, 3600, 7200, 14400};
    const double dark = gn_sim_world_config(s.w)->det.dark_offset;
    const double want = 0.5 / M_PI * cos(30 * M_PI / 180);
    double lo_det = 1e9, hi_det = 0;
    for (size_t k = 0; k < sizeof times / sizeof times[0]; k++) {
        gn_clock_sleep_until(s.clk, t_on + times[k]);
        double rsum = 0, dsum = 0;
        const int n = 100;
        for (int j = 0; j < n; j++) {
            gn_reading r;
            double m0, m1; /* the monitor before and after: its mean is at the mid time */
            CHECK(gn_monitor_read(&s.mon, &m0, &e) == 0);
            CHECK(gn_detector_read(&s.det, &r, &e) == 0);
            CHECK(gn_monitor_read(&s.mon, &m1, &e) == 0);
            rsum += (r.value - dark) / (0.5 * (m0 + m1));
            dsum += r.value - dark;
        }
        /* Per reading: lamp noise 0.1 % on each, monitor 0.05 %, detector up to 0.2 % early
         * in the warm-up: σ ≲ 0.25 %, / sqrt(100). */
        CHECK_NEAR(rsum / n, want, 0.0015, 0);
        lo_det = fmin(lo_det, dsum / n);
        hi_det = fmax(hi_det, dsum / n);
    }
    CHECK_MSG(hi_det / lo_det > 20, "detector moved only %g..%g", lo_det, hi_det);
    CHECK_MSG(e.code == 0, "%s", e.msg);
    /* Drift seen by the monitor alone: −0.2 %/h between hour 4 and hour 6. */
    double m4 = 0, m6 = 0, m;
    for (int j = 0; j < 400; j++) {
        CHECK(gn_monitor_read(&s.mon, &m, &e) == 0);
        m4 += m / 400;
    }
    gn_clock_sleep_until(s.clk, gn_clock_now(s.clk) + 7200);
    for (int j = 0; j < 400; j++) {
        CHECK(gn_monitor_read(&s.mon, &m, &e) == 0);
        m6 += m / 400;
    }
    CHECK_NEAR(m6 / m4, (1 - 0.002 * 6.0) / (1 - 0.002 * 4.0), 0, 4e-4);
    /* Monitor noise: lamp noise and the monitor's own 5e-4 add in quadrature. */
    double s1 = 0, s2 = 0;
    const int nm = 20000;
    for (int j = 0; j < nm; j++) {
        CHECK(gn_monitor_read(&s.mon, &m, &e) == 0);
        s1 += m;
        s2 += m * m;
    }
    double mm = s1 / nm, rel_var = (s2 / nm - mm * mm) / (mm * mm);
    CHECK_NEAR(rel_var, lc->noise * lc->noise + 5e-4 * 5e-4, 0.05, 0);

    /* Standby: a low setpoint, relaxing with the warm-up time constant. */
    double t_sb = gn_clock_now(s.clk), l0 = gn_sim_lamp_output(s.w, t_sb);
    CHECK(gn_source_power(&s.src, lm->standby, &e) == 0);
    CHECK(gn_source_status_get(&s.src, &ss, &e) == 0);
    CHECK(ss.flags & GN_SOURCE_STANDBY);
    double on_h = (t_sb - t_on) / 3600, d0 = 1 - 0.002 * on_h,
           d1 = 1 - 0.002 * (on_h + 300.0 / 3600);
    CHECK_NEAR(gn_sim_lamp_output(s.w, t_sb + 300), (0.3 + (l0 / d0 - 0.3) * exp(-1)) * d1, 1e-12,
               0);
    char why[128];
    CHECK(!gn_sim_world_safe(s.w, why, sizeof why)); /* shutter still open */
    CHECK(gn_shutter_open(&s.sh, 0, &e) == 0);
    CHECK_MSG(gn_sim_world_safe(s.w, why, sizeof why), "%s", why);
    gn_err_clear(&e);
    CHECK(gn_source_power(&s.src, 1.5, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "device lamp (sim-source): set_power: power 1.5"), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_source_power(&s.src, 1, &e) == 0);
    CHECK(!gn_sim_world_safe(s.w, NULL, 0)); /* full power */
    CHECK(gn_source_on(&s.src, 0, &e) == 0);
    CHECK(gn_monitor_read(&s.mon, &m, &e) == 0);
    CHECK(m == 0 && gn_sim_lamp_output(s.w, gn_clock_now(s.clk)) == 0);
    CHECK(gn_source_status_get(&s.src, &ss, &e) == 0);
    CHECK(ss.flags == 0 && ss.on_for == 0);
    CHECK(gn_sim_world_safe(s.w, NULL, 0));
    CHECK_MSG(e.code == 0, "%s", e.msg);
    st_free(&s);
    return check_done("test_sim_lamp");
}
