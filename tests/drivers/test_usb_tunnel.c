/* test_usb_tunnel.c — the "usb" detector driver over the tunnel seam against the USB
 * head simulator (sim/wire_usb.c) on a wire hub with a scaled wall clock (×20). Checks
 * against the sim world's ground truth: a READ's value against scale · gn_sim_signal_at +
 * dark offset within the noise (signal bracketed over the READ's round trip), its time
 * inside the call; streaming: count against rate × the measured stream duration,
 * consecutive readings exactly 1/rate apart; every fault: SILENCE → timeout then the next
 * op works, GARBAGE and PARTIAL → GN_EFORMAT, UNPLUG → "unplugged" until replug, then the
 * next op reopens, re-sends CONFIGURE (the sim head is reconfigured behind the driver's
 * back meanwhile, so the gain shows whether it was) and reads again. */
#include "check.h"
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct rig {
    gn_clock *clk;
    gn_sim_sample *sample;
    gn_wire *w;
    gn_wire_usb *u;
    gn_dev det;
    double scale, dark, lamp_noise;
    const gn_sim_detector_cfg *dc;
    const gn_detector_model *dm;
} rig;

static int open_usb(rig *r, gn_dev *d, const char *port, gn_err *e)
{
    gn_dev_opt opts[2] = {{"port", port}, {"timeout", "0.2"}};
    gn_dev_config c = {"detector", "usb", opts, 2, "test:[device.detector]"};
    return gn_dev_open(d, gn_drivers_registry(), GN_DEV_DETECTOR, &c, r->clk, NULL, e);
}

static void setup(rig *r)
{
    memset(r, 0, sizeof *r);
    gn_err e;
    gn_err_clear(&e);
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    r->clk = gn_clock_wall_scaled_new(0, 20);
    r->sample = gn_sim_sample_new();
    CHECK(gn_sim_sample_ready(r->sample, &e) == 0);
    if (gn_wire_new(&r->w, &cfg, r->sample, r->clk, &e)) {
        fprintf(stderr, "wire: %s\n", e.msg);
        exit(1);
    }
    r->dc = &gn_sim_world_config(gn_wire_world(r->w))->det;
    r->dm = &gn_sim_world_config(gn_wire_world(r->w))->model.det;
    r->scale = r->dc->scale;
    r->dark = r->dc->dark_offset;
    r->lamp_noise = gn_sim_world_config(gn_wire_world(r->w))->lamp.noise;
    gn_wire_lock(r->w);
    CHECK(gn_source_on(gn_wire_device(r->w, "source"), 1, &e) == 0);
    CHECK(gn_shutter_open(gn_wire_device(r->w, "shutter"), 1, &e) == 0);
    gn_wire_unlock(r->w);
    CHECK(gn_wire_usb_tcp(&r->u, r->w, "detector", "127.0.0.1", 0, &e) == 0);
    char port[64];
    snprintf(port, sizeof port, "tcp:127.0.0.1:%d", gn_wire_usb_port(r->u));
    if (open_usb(r, &r->det, port, &e)) {
        fprintf(stderr, "open: %s\n", e.msg);
        exit(1);
    }
    CHECK(gn_wire_usb_requests(r->u) == 2); /* IDENT, STATUS */
    /* Let the shutter open and the lamp come up a little (10 simulated s). */
    gn_clock_sleep_until(r->clk, gn_clock_now(r->clk) + 10);
}

static void teardown(rig *r)
{
    gn_dev_close(&r->det);
    gn_wire_usb_stop(r->u);
    gn_wire_free(r->w);
    gn_sim_sample_free(r->sample);
    gn_clock_free(r->clk);
}

/* Expected mean reading range over [t1, t2] (world truth under the hub lock). Callers
 * allow 6 rms of noise: the range's floor, shot noise and the lamp's per-reading noise. */
static void truth(rig *r, double t1, double t2, double *lo, double *hi)
{
    gn_wire_lock(r->w);
    *lo = INFINITY;
    *hi = -INFINITY;
    for (int k = 0; k <= 4; k++) {
        double v =
            r->scale * gn_sim_signal_at(gn_wire_world(r->w), t1 + (t2 - t1) * k / 4) + r->dark;
        *lo = fmin(*lo, v);
        *hi = fmax(*hi, v);
    }
    gn_wire_unlock(r->w);
}

/* One READ checked against the truth; returns its gain (-1 on failure). */
static int checked_read(rig *r, const char *what)
{
    gn_err e;
    gn_err_clear(&e);
    gn_reading rd;
    double t1 = gn_clock_now(r->clk);
    int rc = gn_detector_read(&r->det, &rd, &e);
    double t2 = gn_clock_now(r->clk);
    CHECK_MSG(rc == 0, "%s: %s", what, e.msg);
    if (rc)
        return -1;
    CHECK(rd.t >= t1 && rd.t <= t2);
    CHECK(rd.gain >= 0 && rd.gain < r->dm->ngains);
    double lo, hi;
    truth(r, t1, t2, &lo, &hi);
    double sig = fmax(hi - r->dark, 0);
    double tol = 6 * (r->dc->noise_floor[rd.gain] + sqrt(r->dc->shot * sig) + r->lamp_noise * sig);
    CHECK_MSG(rd.value >= lo - tol && rd.value <= hi + tol,
              "%s: value %.9g, truth [%.9g, %.9g] ± %g", what, rd.value, lo, hi, tol);
    CHECK(isnan(rd.ax[0]) && isnan(rd.monitor));
    return rd.gain;
}

static void test_read(rig *r, int *gain)
{
    gn_err e;
    gn_err_clear(&e);
    gn_detector_cfg c = {-1, 0.01, 100};
    CHECK_MSG(gn_detector_configure(&r->det, &c, &e) == 0, "%s", e.msg);
    double lo, hi;
    double now = gn_clock_now(r->clk);
    truth(r, now, now, &lo, &hi);
    CHECK_MSG(lo - r->dark > 100 * r->dc->noise_floor[r->dm->ngains - 1],
              "the lit signal %g should stand well above the noise", lo - r->dark);
    for (int k = 0; k < 5; k++)
        *gain = checked_read(r, "read");
    /* A range error from the head comes back as GN_ERANGE naming the command. */
    gn_detector_cfg bad = {r->dm->ngains + 3, 0.01, 100};
    CHECK(gn_detector_configure(&r->det, &bad, &e) == GN_ERANGE);
    CHECK_MSG(strstr(e.msg, "device detector (usb): configure: CONFIGURE: head status 3") != NULL,
              "%s", e.msg);
}

static void test_stream(rig *r, int gain)
{
    gn_err e;
    gn_err_clear(&e);
    const double rate = 200;
    gn_detector_cfg c = {gain, 0, rate};
    CHECK_MSG(gn_detector_configure(&r->det, &c, &e) == 0, "%s", e.msg);
    static gn_reading all[4000];
    size_t n = 0, got = 0;
    double ta = gn_clock_now(r->clk);
    CHECK_MSG(gn_detector_stream_start(&r->det, &e) == 0, "%s", e.msg);
    double tb = gn_clock_now(r->clk);
    while (gn_clock_now(r->clk) < tb + 3) {
        gn_clock_sleep_until(r->clk, gn_clock_now(r->clk) + 0.4);
        CHECK_MSG(gn_detector_stream_read(&r->det, all + n, 64, &got, &e) == 0, "%s", e.msg);
        n += got;
        if (got == 64) { /* more are waiting: fetch them in a bigger bite */
            CHECK(gn_detector_stream_read(&r->det, all + n, 1000, &got, &e) == 0);
            n += got;
        }
    }
    double tc = gn_clock_now(r->clk);
    CHECK_MSG(gn_detector_stream_stop(&r->det, &e) == 0, "%s", e.msg);
    double td = gn_clock_now(r->clk);
    do {
        CHECK(gn_detector_stream_read(&r->det, all + n, 300, &got, &e) == 0);
        n += got;
    } while (got > 0 && n < 3000);
    CHECK_MSG(n + 1 >= (size_t)floor((tc - tb) * rate) && n <= (size_t)ceil((td - ta) * rate) + 1,
              "%zu readings in a stream of [%g, %g] s at %g Hz", n, tc - tb, td - ta, rate);
    CHECK(n > 0 && all[0].t >= ta && all[0].t <= tb + 1 / rate);
    CHECK(n > 0 && all[n - 1].t <= td + 1 / rate);
    int steps = 1, bad = 0;
    for (size_t k = 1; k < n; k++) {
        steps &= fabs(all[k].t - all[k - 1].t - 1 / rate) < 1e-9;
        double lo, hi;
        truth(r, all[k].t - 1 / rate, all[k].t + 1 / rate, &lo, &hi);
        double sig = fmax(hi - r->dark, 0);
        double tol = 6 * (r->dc->noise_floor[gain] + sqrt(r->dc->shot * sig) + r->lamp_noise * sig);
        bad += !(all[k].value >= lo - tol && all[k].value <= hi + tol) || all[k].gain != gain;
    }
    CHECK_MSG(steps, "stream readings are not 1/rate apart");
    CHECK_MSG(bad == 0, "%d of %zu stream readings off the truth", bad, n);
    /* READ while streaming is refused by the head. */
    CHECK(gn_detector_stream_start(&r->det, &e) == 0);
    CHECK(gn_detector_read(&r->det, &all[0], &e) == GN_ESTATE);
    CHECK(gn_detector_stream_stop(&r->det, &e) == 0);
}

static void test_faults(rig *r, int gain)
{
    gn_err e;
    gn_detector_cfg c = {gain, 0.01, 100};
    gn_err_clear(&e);
    CHECK_MSG(gn_detector_configure(&r->det, &c, &e) == 0, "%s", e.msg);
    gn_reading rd;
    CHECK(gn_wire_usb_inject(r->u, GN_WF_DROP, 1, &e) == GN_EINVAL);
    /* SILENCE: no reply, the driver times out; the next op works. */
    gn_err_clear(&e);
    CHECK(gn_wire_usb_inject(r->u, GN_WF_SILENCE, 1, &e) == 0);
    CHECK(gn_detector_read(&r->det, &rd, &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "device detector (usb): read: READ: timeout") != NULL, "%s", e.msg);
    checked_read(r, "after silence");
    /* GARBAGE: bytes that are no reply frame. */
    gn_err_clear(&e);
    CHECK(gn_wire_usb_inject(r->u, GN_WF_GARBAGE, 1, &e) == 0);
    CHECK(gn_detector_read(&r->det, &rd, &e) == GN_EFORMAT);
    CHECK_MSG(strstr(e.msg, "device detector (usb): read: READ: reply command byte") != NULL, "%s",
              e.msg);
    checked_read(r, "after garbage");
    /* PARTIAL: half a frame in one short transfer. */
    gn_err_clear(&e);
    CHECK(gn_wire_usb_inject(r->u, GN_WF_PARTIAL, 1, &e) == 0);
    CHECK(gn_detector_read(&r->det, &rd, &e) == GN_EFORMAT);
    CHECK_MSG(strstr(e.msg, "READ: reply length field 10, but 2 payload bytes") != NULL, "%s",
              e.msg);
    checked_read(r, "after partial");
    /* PARTIAL on a 6-byte reply (CONFIGURE): 3 bytes. */
    gn_err_clear(&e);
    CHECK(gn_wire_usb_inject(r->u, GN_WF_PARTIAL, 1, &e) == 0);
    CHECK(gn_detector_configure(&r->det, &c, &e) == GN_EFORMAT);
    CHECK_MSG(strstr(e.msg, "CONFIGURE: short reply frame: 3 bytes") != NULL, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_detector_configure(&r->det, &c, &e) == 0);
    /* UNPLUG: gone until replugged, then back with its configuration restored. */
    CHECK(gn_wire_usb_inject(r->u, GN_WF_UNPLUG, 1, &e) == 0);
    CHECK(gn_detector_read(&r->det, &rd, &e) == GN_EIO);
    CHECK_MSG(strncmp(e.msg, "device detector (usb): read: unplugged", 38) == 0, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_detector_read(&r->det, &rd, &e) == GN_EIO); /* reopen refused */
    CHECK_MSG(strstr(e.msg, "read: unplugged (reopen: tunnel") != NULL, "%s", e.msg);
    /* The head comes back powered-up: another gain than the driver configured. */
    int other = gain > 0 ? gain - 1 : gain + 1;
    gn_detector_cfg pc = {other, 0.01, 100};
    gn_err_clear(&e);
    gn_wire_lock(r->w);
    CHECK(gn_detector_configure(gn_wire_device(r->w, "detector"), &pc, &e) == 0);
    gn_wire_unlock(r->w);
    unsigned long q0 = gn_wire_usb_requests(r->u);
    gn_wire_usb_replug(r->u);
    CHECK(checked_read(r, "after replug") == gain);
    CHECK(gn_wire_usb_requests(r->u) - q0 == 2); /* CONFIGURE again, then READ */
    checked_read(r, "after replug, again");
}

static void test_open_errors(rig *r)
{
    gn_err e;
    gn_err_clear(&e);
    gn_dev d;
    CHECK(open_usb(r, &d, "tcp:127.0.0.1", &e) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "need tcp:HOST:PORT") != NULL, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_wire_usb_inject(r->u, GN_WF_UNPLUG, 1, &e) == 0);
    CHECK(open_usb(r, &d, "tcp:127.0.0.1:1", &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "device detector (usb): open: tunnel: tcp 127.0.0.1:1: connect") != NULL, "%s",
              e.msg);
    gn_wire_usb_replug(r->u);
}

int main(void)
{
    rig r;
    setup(&r);
    int gain = 0;
    test_read(&r, &gain);
    if (gain >= 0) {
        test_stream(&r, gain);
        test_faults(&r, gain);
    }
    test_open_errors(&r);
    teardown(&r);
    return check_done("test_usb_tunnel");
}
