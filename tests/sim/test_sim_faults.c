/* test_sim_faults.c — every injected fault kind surfaces through the gn_* wrappers as an
 * error or flag naming the device: timeout (and the clock it costs), stall (FAULT, moves
 * refused until homed), lamp failure, saturation, garbage, gone (with each device's
 * fail-safe), repeated and probabilistic faults; the safe-state commands still work and
 * leave the instrument safe. */
#include "simtest.h"

static void fault(gn_sim_config *c, gn_fault_kind kind, const char *dev, double at, double prob,
                  int once)
{
    gn_sim_fault *f = &c->faults[c->nfaults++];
    f->kind = kind;
    snprintf(f->device, sizeof f->device, "%s", dev);
    f->at = at;
    f->prob = prob;
    f->once = once;
}

static void at(simtest *s, double t)
{
    gn_clock_sleep_until(s->clk, t);
}

int main(void)
{
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    fault(&cfg, GN_FAULT_TIMEOUT, "det_axis1", 100, 1, 1);
    fault(&cfg, GN_FAULT_STALL, "sample_theta", 200, 1, 1);
    fault(&cfg, GN_FAULT_LAMP, "lamp", 300, 1, 1);
    fault(&cfg, GN_FAULT_SATURATE, "det", 400, 1, 1);
    fault(&cfg, GN_FAULT_GARBAGE, "monitor", 500, 1, 1);
    fault(&cfg, GN_FAULT_GARBAGE, "det", 550, 1, 1);
    fault(&cfg, GN_FAULT_GONE, "shutter", 600, 1, 1);
    fault(&cfg, GN_FAULT_GONE, "det_axis2", 700, 1, 1);
    fault(&cfg, GN_FAULT_TIMEOUT, "lamp", 800, 1, 0);
    fault(&cfg, GN_FAULT_TIMEOUT, "monitor", 900, 0.3, 0);
    fault(&cfg, GN_FAULT_GONE, "det", 5000, 1, 1);
    simtest s;
    st_init(&s, &cfg, 1); /* homing is over long before t = 100 */
    gn_err e;
    gn_axis_status st;
    gn_reading r;
    double m;
    gn_err_clear(&e);
    CHECK(gn_source_on(&s.src, 1, &e) == 0);
    CHECK(gn_shutter_open(&s.sh, 1, &e) == 0);
    CHECK(st_move_wait(&s, GN_AX_DET1, 30, &e) == 0);
    CHECK_MSG(e.code == 0, "%s", e.msg);

    /* timeout: costs the timeout on the clock, then the axis answers again */
    at(&s, 100);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET1], 40, &e) == GN_EIO);
    CHECK_MSG(contains(e.msg, "device det_axis1 (sim-axis): move_abs: timeout after 1 s"), "%s",
              e.msg);
    CHECK_NEAR(gn_clock_now(s.clk), 101, 1e-12, 0);
    CHECK(gn_sim_axis_position(s.w, GN_AX_DET1, 102) == 30); /* the command was lost */
    gn_err_clear(&e);
    CHECK(st_move_wait(&s, GN_AX_DET1, 40, &e) == 0);

    /* stall: the move ends halfway with FAULT; moves are refused until homed */
    at(&s, 200);
    double t0 = gn_clock_now(s.clk);
    CHECK(gn_axis_move(&s.ax[GN_AX_SAMPLE_THETA], 40, &e) == 0);
    at(&s, t0 + 5);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_SAMPLE_THETA], &st, &e) == 0);
    CHECK((st.flags & (GN_AXIS_FAULT | GN_AXIS_MOVING | GN_AXIS_HOMED)) == GN_AXIS_FAULT);
    CHECK_NEAR(st.position, 20, 0, 1e-9); /* symmetric profile: half time = half way */
    CHECK_NEAR(st.done_at, t0 + 0.5 * (40.0 / 30 + 0.5), 1e-12, 0);
    CHECK(gn_axis_move(&s.ax[GN_AX_SAMPLE_THETA], 10, &e) == GN_ESTATE);
    CHECK_MSG(contains(e.msg, "device sample_theta (sim-axis): move_abs: drive fault"), "%s",
              e.msg);
    gn_err_clear(&e);
    CHECK(gn_axis_home(&s.ax[GN_AX_SAMPLE_THETA], &e) == 0);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_SAMPLE_THETA], &st, &e) == 0);
    at(&s, st.done_at);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_SAMPLE_THETA], &st, &e) == 0);
    CHECK((st.flags & (GN_AXIS_FAULT | GN_AXIS_HOMED)) == GN_AXIS_HOMED);
    CHECK(st_move_wait(&s, GN_AX_SAMPLE_THETA, 10, &e) == 0);
    CHECK_MSG(e.code == 0, "%s", e.msg);

    /* lamp failure at 300: output 0 for detector and monitor, FAULT on the source */
    at(&s, 299);
    CHECK(gn_monitor_read(&s.mon, &m, &e) == 0);
    CHECK(m > 0.5); /* warming up since t ≈ 14 s */
    at(&s, 300);
    gn_source_status ss;
    CHECK(gn_source_status_get(&s.src, &ss, &e) == 0);
    CHECK((ss.flags & GN_SOURCE_FAULT) && ss.power == 0);
    CHECK(gn_monitor_read(&s.mon, &m, &e) == 0);
    CHECK(m == 0);
    CHECK(gn_sim_signal_at(s.w, 300.5) == 0);
    gn_detector_cfg dc = {-1, 0.01, 1000};
    CHECK(gn_detector_configure(&s.det, &dc, &e) == 0);
    CHECK(gn_detector_read(&s.det, &r, &e) == 0);
    CHECK(fabs(r.value - cfg.det.dark_offset) < 1e-5);

    /* saturate: one reading beyond every range */
    at(&s, 400);
    CHECK(gn_detector_read(&s.det, &r, &e) == 0);
    CHECK(r.flags & GN_READ_SATURATED);
    CHECK(r.gain == 0 && r.value == cfg.model.det.full_scale[0]);
    CHECK(gn_detector_read(&s.det, &r, &e) == 0);
    CHECK(!(r.flags & GN_READ_SATURATED));

    /* garbage */
    at(&s, 500);
    CHECK(gn_monitor_read(&s.mon, &m, &e) == GN_EFORMAT);
    CHECK_MSG(contains(e.msg, "device monitor (sim-monitor): read: garbled reply \""), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_monitor_read(&s.mon, &m, &e) == 0);
    at(&s, 550);
    CHECK(gn_detector_read(&s.det, &r, &e) == GN_EFORMAT);
    CHECK_MSG(contains(e.msg, "device det (sim-detector): read: garbled reply"), "%s", e.msg);
    gn_err_clear(&e);

    /* gone: the shutter springs shut and stays unreachable */
    at(&s, 600);
    CHECK(gn_sim_shutter_transmission(s.w, 600) == 1);
    int open = -1;
    CHECK(gn_shutter_state(&s.sh, &open, &e) == GN_EIO);
    CHECK_MSG(contains(e.msg, "device shutter (sim-shutter): state: device gone"), "%s", e.msg);
    CHECK(gn_sim_shutter_transmission(s.w, 600 + cfg.model.shutter_time) == 0);
    gn_err_clear(&e);
    CHECK(gn_shutter_open(&s.sh, 0, &e) == GN_EIO);
    CHECK_MSG(contains(e.msg, "device shutter (sim-shutter): set_open: device gone"), "%s", e.msg);
    gn_err_clear(&e);

    /* gone while moving: the controller's watchdog stops the axis */
    at(&s, 699.9);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET2], 80, &e) == 0);
    at(&s, 700);
    CHECK(gn_axis_status_get(&s.ax[GN_AX_DET2], &st, &e) == GN_EIO);
    CHECK_MSG(contains(e.msg, "device det_axis2 (sim-axis): status: device gone"), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_axis_stop(&s.ax[GN_AX_DET2], &e) == GN_EIO); /* can't even stop it ... */
    gn_err_clear(&e);
    at(&s, 701); /* ... but it has stopped: 0.1 s in at 2000 deg/s² → 10°, decel 0.1 s */
    CHECK_NEAR(gn_sim_axis_position(s.w, GN_AX_DET2, 701), 20, 0, 1e-9);
    CHECK(gn_sim_axis_velocity(s.w, GN_AX_DET2, 701) == 0);

    /* repeated timeouts on the lamp: standby and off still work (safe-state commands) */
    at(&s, 800);
    for (int k = 0; k < 3; k++) {
        CHECK(gn_source_status_get(&s.src, &ss, &e) == GN_EIO);
        CHECK_MSG(contains(e.msg, "device lamp (sim-source): status: timeout"), "%s", e.msg);
        gn_err_clear(&e);
    }
    CHECK(gn_source_power(&s.src, cfg.model.lamp.standby, &e) == 0);
    CHECK_MSG(e.code == 0, "%s", e.msg);

    /* a fault with probability 0.3 per operation */
    at(&s, 900);
    int fails = 0;
    for (int k = 0; k < 1000; k++) {
        gn_err_clear(&e);
        if (gn_monitor_read(&s.mon, &m, &e)) {
            fails++;
            CHECK(contains(e.msg, "device monitor (sim-monitor): read: timeout"));
        }
    }
    CHECK_MSG(fails > 230 && fails < 370, "%d of 1000 reads timed out", fails);
    gn_err_clear(&e);

    /* the detector goes while streaming */
    at(&s, 4999); /* the failed reads above cost ~300 s of timeouts */
    CHECK(gn_detector_configure(&s.det, &(gn_detector_cfg){-1, 1e-3, 1000}, &e) == 0);
    CHECK(gn_detector_stream_start(&s.det, &e) == 0);
    at(&s, 5000.5);
    gn_reading buf[16];
    size_t n;
    CHECK(gn_detector_stream_read(&s.det, buf, 16, &n, &e) == GN_EIO);
    CHECK_MSG(contains(e.msg, "device det (sim-detector): stream_read: device gone"), "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_detector_stream_stop(&s.det, &e) == GN_EIO);
    gn_err_clear(&e);

    /* safe state: stop every axis that answers, close, standby */
    CHECK(gn_axis_move(&s.ax[GN_AX_DET1], 150, &e) == 0);
    at(&s, gn_clock_now(s.clk) + 0.2);
    CHECK(!gn_sim_world_safe(s.w, NULL, 0));
    for (int k = 0; k < GN_NAXES; k++) {
        gn_err_clear(&e);
        int rc = gn_axis_stop(&s.ax[k], &e);
        CHECK(rc == 0 || k == GN_AX_DET2);
    }
    gn_err_clear(&e);
    gn_shutter_open(&s.sh, 0, &e);
    gn_err_clear(&e);
    CHECK(gn_source_power(&s.src, cfg.model.lamp.standby, &e) == 0);
    at(&s, gn_clock_now(s.clk) + 1);
    char why[160];
    CHECK_MSG(gn_sim_world_safe(s.w, why, sizeof why), "%s", why);
    st_free(&s);
    return check_done("test_sim_faults");
}
