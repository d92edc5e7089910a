/* test_usb_umockdev.c — the "usb" driver's real libusb seam (seam_libusb.c) on a fake
 * head that umockdev builds from the hand-written tests/data/usb/head.umockdev and
 * replays from head.ioctl (run by ctest under umockdev-run). The test opens the head by
 * VID:PID and checks IDENT, CONFIGURE and READ give the values encoded by hand in the
 * script (value 0.15625 µA, gain 2, saturated), that a missing VID:PID is a clear open
 * error, and that an unscripted transfer fails the op with a clear GN_EIO. Exit 77 only
 * when not run under umockdev (it needs its LD_PRELOAD). */
#include "check.h"
#include "usb/usb.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int open_head(gn_dev *d, const char *pid, gn_clock *clk, gn_err *e)
{
    gn_dev_opt opts[3] = {{"vid", "1209"}, {"pid", pid}, {"timeout", "0.2"}};
    gn_dev_config c = {"detector", "usb", opts, 3, "test:[device.detector]"};
    return gn_dev_open(d, gn_drivers_registry(), GN_DEV_DETECTOR, &c, clk, NULL, e);
}

int main(void)
{
    if (!getenv("UMOCKDEV_DIR")) {
        printf("test_usb_umockdev: not under umockdev-run (no UMOCKDEV_DIR): skipped\n");
        return 77;
    }
    gn_clock *clk = gn_clock_wall_new();
    gn_err e;
    gn_err_clear(&e);
    gn_dev d;
    CHECK(open_head(&d, "4712", clk, &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "device detector (usb): open: no USB device 1209:4712 present") != NULL,
              "%s", e.msg);
    gn_err_clear(&e);
    int rc = open_head(&d, "4711", clk, &e);
    CHECK_MSG(rc == 0, "open: %s", e.msg);
    if (rc == 0) {
        gn_usb_ident id;
        char serial[64];
        gn_usb_detector_ident(&d, &id, serial, sizeof serial);
        CHECK(strcmp(id.model, "PH-1") == 0);
        CHECK(strcmp(id.serial, "PH0001") == 0);
        CHECK(id.firmware == 0x010203);
        /* The string descriptor read (a control transfer) does not replay in umockdev
         * 0.17.16: empty, or the real string if a later version replays it. */
        CHECK_MSG(serial[0] == 0 || strcmp(serial, "PH0001") == 0, "serial '%s'", serial);
        printf("usb serial string under umockdev: '%s'\n", serial);
        gn_detector_cfg c = {2, 0.01, 100};
        CHECK_MSG(gn_detector_configure(&d, &c, &e) == 0, "configure: %s", e.msg);
        gn_reading r;
        double t1 = gn_clock_now(clk);
        CHECK_MSG(gn_detector_read(&d, &r, &e) == 0, "read: %s", e.msg);
        double t2 = gn_clock_now(clk);
        CHECK(r.value == 0.15625);
        CHECK(r.gain == 2 && r.flags == GN_READ_SATURATED && r.integ == 0.01);
        CHECK(r.t >= t1 && r.t <= t2);
        /* READ seq 5 is not in the script: umockdev refuses the URB. */
        gn_err_clear(&e);
        CHECK(gn_detector_read(&d, &r, &e) == GN_EIO);
        CHECK_MSG(strstr(e.msg, "device detector (usb): read: ") == e.msg &&
                      strstr(e.msg, "READ: bulk OUT 0x02: LIBUSB_ERROR") != NULL,
                  "%s", e.msg);
        printf("unscripted transfer: %s\n", e.msg);
        gn_dev_close(&d);
    }
    gn_clock_free(clk);
    return check_done("test_usb_umockdev");
}
