/* test_serial_lockin.c — the "serial" detector and monitor (SR830-style lock-in) against
 * line simulators in front of sim-detector and sim-monitor, the head parked at 30° on
 * the reflection side with the lamp warm and the shutter open. References: the world's
 * noise-free signal (gn_sim_signal_at × scale + dark offset) and lamp output. Checks a
 * stop-and-go read, saturation on a too-sensitive range and auto-ranging out of it,
 * streaming (≈ rate × duration readings, increasing t, values), the monitor, a refused
 * SENS index, and injected faults (error or retry, the next call works). */
#include "serial_rig.h"

#define DARK 2e-5 /* gn_sim_config_default's det.dark_offset */

static double truth_at(rig *r, double t)
{
    gn_wire_lock(r->w);
    double v = gn_sim_signal_at(rig_world(r), t) * 1.0 + DARK; /* det.scale = 1 */
    gn_wire_unlock(r->w);
    return v;
}

static double lamp_now(rig *r)
{
    gn_wire_lock(r->w);
    double v = gn_sim_lamp_output(rig_world(r), gn_clock_now(r->clk));
    gn_wire_unlock(r->w);
    return v;
}

/* Wait until a hub axis is at rest (at most 30 simulated s). */
static void wait_axis(rig *r, const char *name)
{
    for (int k = 0; k < 300; k++) {
        gn_axis_status st;
        gn_err e;
        gn_err_clear(&e);
        gn_wire_lock(r->w);
        int rc = gn_axis_status_get(gn_wire_device(r->w, name), &st, &e);
        gn_wire_unlock(r->w);
        if (rc || !(st.flags & GN_AXIS_MOVING))
            return;
        rig_sleep(r, 0.1);
    }
}

/* The scene, through the hub's own sim devices: head at det1 = 30°, lamp on, shutter
 * open, warm. */
static void scene(rig *r)
{
    gn_err e;
    gn_err_clear(&e);
    for (int k = GN_AX_DET1; k <= GN_AX_DET2; k++) {
        gn_wire_lock(r->w);
        CHECK(gn_axis_home(gn_wire_device(r->w, gn_axis_names[k]), &e) == 0);
        gn_wire_unlock(r->w);
        wait_axis(r, gn_axis_names[k]);
    }
    gn_wire_lock(r->w);
    CHECK_MSG(gn_axis_move(gn_wire_device(r->w, gn_axis_names[GN_AX_DET1]), 30, &e) == 0, "%s",
              e.msg);
    CHECK(gn_source_on(gn_wire_device(r->w, "source"), 1, &e) == 0);
    gn_wire_unlock(r->w);
    wait_axis(r, gn_axis_names[GN_AX_DET1]);
    gn_wire_lock(r->w);
    CHECK(gn_shutter_open(gn_wire_device(r->w, "shutter"), 1, &e) == 0);
    gn_wire_unlock(r->w);
    for (int k = 0; k < 200 && lamp_now(r) < 0.999; k++)
        rig_sleep(r, 0.1);
    CHECK(lamp_now(r) >= 0.999);
}

int main(void)
{
    rig r;
    gn_err e;
    gn_reading rd;
    if (rig_new(&r, "detector", "sr830"))
        return 1;
    scene(&r);
    CHECK_MSG(rig_open(&r, &r.dev, GN_DEV_DETECTOR, "detector", r.port, &e, NULL) == 0, "%s",
              e.msg);

    /* Stop-and-go on range 3 (1 µA full scale). */
    gn_detector_cfg dc = {3, 0.1, 64};
    gn_err_clear(&e);
    CHECK_MSG(gn_detector_configure(&r.dev, &dc, &e) == 0, "%s", e.msg);
    double t_before = gn_clock_now(r.clk);
    gn_err_clear(&e);
    CHECK_MSG(gn_detector_read(&r.dev, &rd, &e) == 0, "%s", e.msg);
    double truth = truth_at(&r, rd.t);
    CHECK(truth > 0.05); /* a lit Lambertian sample at 30°: a real signal to compare */
    CHECK_NEAR(rd.value, truth, 0.01, 2e-4);
    CHECK(rd.gain == 3 && !(rd.flags & GN_READ_SATURATED));
    CHECK(rd.t > t_before && rd.t < gn_clock_now(r.clk));
    CHECK_NEAR(rd.integ, 0.1, 1e-12, 0);

    /* Range 5 (0.01 µA full scale) overloads; auto-range steps out of it. */
    dc.gain = 5;
    CHECK(gn_detector_configure(&r.dev, &dc, &e) == 0);
    CHECK(gn_detector_read(&r.dev, &rd, &e) == 0);
    CHECK(rd.flags & GN_READ_SATURATED);
    dc.gain = -1;
    CHECK(gn_detector_configure(&r.dev, &dc, &e) == 0);
    gn_err_clear(&e);
    CHECK_MSG(gn_detector_read(&r.dev, &rd, &e) == 0, "%s", e.msg);
    CHECK((rd.flags & GN_READ_RANGED) && !(rd.flags & GN_READ_SATURATED));
    CHECK_MSG(rd.gain <= 3, "auto-ranged to %d", rd.gain);
    CHECK_NEAR(rd.value, truth_at(&r, rd.t), 0.01, 2e-4);

    /* A SENS index the instrument does not have. */
    dc.gain = 9;
    gn_err_clear(&e);
    CHECK(gn_detector_configure(&r.dev, &dc, &e) == GN_ERANGE);
    CHECK_MSG(strstr(e.msg, "'SENS 9'") &&
                  (strstr(e.msg, "not accepted") || strstr(e.msg, "refused (ERR SENS")),
              "%s", e.msg);
    dc.gain = 3; /* and the next exchange works */
    gn_err_clear(&e);
    CHECK_MSG(gn_detector_configure(&r.dev, &dc, &e) == 0, "%s", e.msg);

    /* Faults on a read: silence is an error naming the command; the next read works;
     * a dropped connection is reconnected and the read succeeds. */
    dc.gain = 3;
    CHECK(gn_detector_configure(&r.dev, &dc, &e) == 0);
    CHECK(gn_wire_line_inject(r.line, GN_WF_SILENCE, 1, &e) == 0);
    gn_err_clear(&e);
    CHECK(gn_detector_read(&r.dev, &rd, &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "device detector (serial): read: 'OUTP? 3'") &&
                  strstr(e.msg, "no reply"),
              "%s", e.msg);
    gn_err_clear(&e);
    CHECK_MSG(gn_detector_read(&r.dev, &rd, &e) == 0, "%s", e.msg);
    CHECK_NEAR(rd.value, truth_at(&r, rd.t), 0.01, 2e-4);
    CHECK(gn_wire_line_inject(r.line, GN_WF_DROP, 1, &e) == 0);
    gn_err_clear(&e);
    CHECK_MSG(gn_detector_read(&r.dev, &rd, &e) == 0, "%s", e.msg);
    CHECK_NEAR(rd.value, truth_at(&r, rd.t), 0.01, 2e-4);

    /* Streaming at 64 Hz for 10 collections 0.2 simulated s apart, with a partial and a garbage
     * reply on the way (each one failed collection; nothing lost). */
    dc = (gn_detector_cfg){3, 0, 64};
    CHECK(gn_detector_configure(&r.dev, &dc, &e) == 0);
    static gn_reading buf[1024];
    size_t total = 0, n;
    int failed = 0;
    gn_err_clear(&e);
    double t0 = gn_clock_now(r.clk);
    CHECK_MSG(gn_detector_stream_start(&r.dev, &e) == 0, "%s", e.msg);
    double t1 = gn_clock_now(r.clk);
    for (int k = 0; k < 10; k++) { /* a fault's 0.2 s timeout is 4 simulated s */
        rig_sleep(&r, 0.2);
        if (k == 2)
            gn_wire_line_inject(r.line, GN_WF_PARTIAL, 1, &e);
        if (k == 5)
            gn_wire_line_inject(r.line, GN_WF_GARBAGE, 1, &e);
        gn_err_clear(&e);
        int rc = gn_detector_stream_read(&r.dev, buf + total, 1024 - total, &n, &e);
        if (rc) {
            failed++;
            CHECK_MSG((k == 2 && rc == GN_EIO && strstr(e.msg, "partial line")) ||
                          (k == 5 && rc == GN_EFORMAT && strstr(e.msg, "garbage")),
                      "k %d: %s", k, e.msg);
            continue;
        }
        total += n;
    }
    double t2 = gn_clock_now(r.clk);
    gn_err_clear(&e);
    CHECK_MSG(gn_detector_stream_stop(&r.dev, &e) == 0, "%s", e.msg);
    double t3 = gn_clock_now(r.clk);
    CHECK(gn_detector_stream_read(&r.dev, buf + total, 1024 - total, &n, &e) == 0);
    total += n;
    CHECK_MSG(failed == 2, "%d failed collections", failed);
    /* The buffer ran from STRT to PAUS. Neither has a reply: the line simulator takes them
     * up a little after the driver's write returned (t1, t3), later under load (under
     * ThreadSanitizer beside other tests STRT landed about 6 readings after t1). So the
     * readings' own times are checked: no gap (consecutive readings 1/64 s apart: the
     * failed collections lost nothing), the count that of their span, the span most of
     * t1 … t2, no more than t0 … t3 holds, and (below) the first at or after t0, the last
     * by t3. */
    double first = total ? buf[0].t : 0, last = total ? buf[total - 1].t : 0, gap = 0;
    CHECK_MSG(fabs((double)total - (64 * (last - first) + 1)) <= 1.5,
              "%zu readings over %.4f s at 64 Hz", total, last - first);
    CHECK_MSG(last - first >= 0.75 * (t2 - t1), "readings span %.3f s of %.3f", last - first,
              t2 - t1);
    CHECK_MSG(total <= 64 * (t3 - t0) + 2, "%zu readings, at most %.0f", total, 64 * (t3 - t0) + 2);
    int increasing = 1, values_ok = 1;
    double sum = 0;
    for (size_t k = 0; k < total; k++) {
        if (k && !(buf[k].t > buf[k - 1].t))
            increasing = 0;
        if (k && buf[k].t - buf[k - 1].t > gap)
            gap = buf[k].t - buf[k - 1].t;
        if (fabs(buf[k].value - truth_at(&r, buf[k].t)) > 0.02 * truth + 5e-4)
            values_ok = 0;
        sum += buf[k].value;
    }
    CHECK(increasing);
    fprintf(stderr, "streamed %zu readings over %.4f s (t1 … t2 %.4f s), largest gap %.4f s\n",
            total, last - first, t2 - t1, gap);
    CHECK_MSG(gap <= 1.5 / 64, "a gap of %.4f s between readings", gap);
    CHECK(values_ok);
    CHECK(total > 0 && buf[0].t >= t0 && buf[total - 1].t <= t3 + 1.0 / 64);
    CHECK_NEAR(sum / (double)(total ? total : 1), truth, 0.005, 1e-4);
    gn_dev_close(&r.dev);

    /* The monitor lock-in: the lamp's output (sim-monitor scale 1). */
    gn_wire_line *ml = NULL;
    gn_err_clear(&e);
    CHECK_MSG(gn_wire_line_tcp(&ml, r.w, "monitor", "sr830", "127.0.0.1", 0, &e) == 0, "%s", e.msg);
    if (ml) {
        char port[64];
        snprintf(port, sizeof port, "tcp:127.0.0.1:%d", gn_wire_line_port(ml));
        gn_dev mon;
        CHECK_MSG(rig_open(&r, &mon, GN_DEV_MONITOR, "monitor", port, &e, NULL) == 0, "%s", e.msg);
        double v = 0;
        gn_err_clear(&e);
        CHECK_MSG(gn_monitor_read(&mon, &v, &e) == 0, "%s", e.msg);
        CHECK_NEAR(v, lamp_now(&r), 0.005, 0);
        CHECK(gn_wire_line_inject(ml, GN_WF_GARBAGE, 1, &e) == 0);
        gn_err_clear(&e);
        CHECK(gn_monitor_read(&mon, &v, &e) == GN_EFORMAT);
        CHECK_MSG(strstr(e.msg, "device monitor (serial): read: 'OUTP? 3'"), "%s", e.msg);
        CHECK(gn_monitor_read(&mon, &v, &e) == 0);
        gn_dev_close(&mon);
        gn_wire_line_stop(ml);
    }
    /* Protocol of the wrong class. */
    const char *kv[] = {"protocol", "scpi-lamp", NULL};
    gn_dev bad;
    CHECK(rig_open(&r, &bad, GN_DEV_DETECTOR, "detector", r.port, &e, kv) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "test:[device.detector]") && strstr(e.msg, "protocol"), "%s", e.msg);
    rig_free(&r);
    return check_done("test_serial_lockin");
}
