/* test_modbus_faults.c — the Modbus drivers' retry, reconnect and error policy against
 * injected wire faults, TCP and RTU: a fault once is absorbed by a retry (the server's
 * request counter shows the extra request), more faults than retries are GN_EIO naming
 * device, op and registers; exceptions are not retried; a dropped connection reconnects;
 * garbage is an error, never a crash; a stopped server is an error naming the device;
 * bad options name the section and key. */
#include "modbus_fixture.h"

static void status_ok(gn_dev *d, const char *what)
{
    gn_axis_status st;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_axis_status_get(d, &st, &e) == 0, "%s: %s", what, e.msg);
}

/* Inject f count times, run one status; returns its rc, *reqs the requests the server saw. */
static int status_with(gn_wire_modbus *s, gn_dev *d, gn_wire_fault f, int count,
                       unsigned long *reqs, gn_err *e)
{
    gn_err_clear(e);
    CHECK(gn_wire_modbus_inject(s, f, count, e) == 0);
    unsigned long r0 = gn_wire_modbus_requests(s);
    gn_axis_status st;
    gn_err_clear(e);
    int rc = gn_axis_status_get(d, &st, e);
    *reqs = gn_wire_modbus_requests(s) - r0;
    return rc;
}

static void faults(int rtu)
{
    fx f;
    fx_open(&f);
    char where[256];
    gn_wire_modbus *s = fx_server(&f, rtu, "det_axis1", where, sizeof where);
    gn_dev d;
    gn_err e;
    const gn_dev_opt o[] = {{"retries", "2"}};
    CHECK_MSG(fx_client(&f, &d, rtu, "det_axis1", where, o, 1, &e) == 0, "%s", e.msg);
    if (!d.drv)
        exit(check_done("test_modbus_faults"));
    const char *drv = rtu ? "device det_axis1 (modbus-rtu): status: input registers 0-5: "
                          : "device det_axis1 (modbus-tcp): status: input registers 0-5: ";
    unsigned long n;

    /* Silence once: the timeout is retried and the second request answered. */
    CHECK_MSG(status_with(s, &d, GN_WF_SILENCE, 1, &n, &e) == 0, "%s", e.msg);
    CHECK(n == 2);
    /* Silence on every try: 1 + 2 retries, then GN_EIO naming device, op, registers. */
    CHECK(status_with(s, &d, GN_WF_SILENCE, 3, &n, &e) == GN_EIO);
    CHECK(n == 3);
    CHECK_MSG(strncmp(e.msg, drv, strlen(drv)) == 0, "%s", e.msg);
    CHECK_MSG(strstr(e.msg, "timed out") && strstr(e.msg, "(3 tries)"), "%s", e.msg);
    status_ok(&d, "after silence");

    /* An exception reply is the controller's answer: not retried, named. */
    CHECK(status_with(s, &d, GN_WF_EXCEPTION, 1, &n, &e) == GN_EIO);
    CHECK(n == 1);
    CHECK_MSG(strstr(e.msg, "exception reply: Slave device or server failure") &&
                  strstr(e.msg, "input registers 0-5"),
              "%s", e.msg);
    /* A write gets the same treatment, naming the holding registers. */
    gn_err_clear(&e);
    CHECK(gn_wire_modbus_inject(s, GN_WF_EXCEPTION, 1, &e) == 0);
    gn_err_clear(&e);
    CHECK(gn_axis_stop(&d, &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "device det_axis1") && strstr(e.msg, "stop: holding registers 11-11"),
              "%s", e.msg);

    if (rtu) {
        /* A bad CRC once is retried; on every try it is GN_EIO "Invalid CRC". */
        CHECK_MSG(status_with(s, &d, GN_WF_CRC, 1, &n, &e) == 0, "%s", e.msg);
        CHECK(n == 2);
        CHECK(status_with(s, &d, GN_WF_CRC, 3, &n, &e) == GN_EIO);
        CHECK(n == 3);
        CHECK_MSG(strstr(e.msg, "Invalid CRC") && strncmp(e.msg, drv, strlen(drv)) == 0, "%s",
                  e.msg);
        gn_err_clear(&e);
        CHECK(gn_wire_modbus_inject(s, GN_WF_DROP, 1, &e) == GN_EINVAL);
    } else {
        /* A dropped connection: reconnect and the retry succeeds. */
        CHECK_MSG(status_with(s, &d, GN_WF_DROP, 1, &n, &e) == 0, "%s", e.msg);
        CHECK(n == 2);
        CHECK(status_with(s, &d, GN_WF_DROP, 3, &n, &e) == GN_EIO);
        CHECK_MSG(strncmp(e.msg, drv, strlen(drv)) == 0, "%s", e.msg);
        gn_err_clear(&e);
        CHECK(gn_wire_modbus_inject(s, GN_WF_CRC, 1, &e) == GN_EINVAL);
    }
    status_ok(&d, "after crc/drop");

    /* Garbage: once absorbed, on every try an error, and the link recovers. */
    CHECK_MSG(status_with(s, &d, GN_WF_GARBAGE, 1, &n, &e) == 0, "%s", e.msg);
    CHECK(n == 2);
    CHECK(status_with(s, &d, GN_WF_GARBAGE, 3, &n, &e) == GN_EIO);
    CHECK_MSG(strncmp(e.msg, drv, strlen(drv)) == 0, "%s", e.msg);
    status_ok(&d, "after garbage");

    /* Faults the protocol does not have are refused. */
    gn_err_clear(&e);
    CHECK(gn_wire_modbus_inject(s, GN_WF_UNPLUG, 1, &e) == GN_EINVAL);

    /* The server goes away: an error naming the device, no hang. */
    gn_wire_modbus_stop(s);
    gn_axis_status st;
    gn_err_clear(&e);
    CHECK(gn_axis_status_get(&d, &st, &e) == GN_EIO);
    CHECK_MSG(strncmp(e.msg, drv, strlen(drv)) == 0, "%s", e.msg);
    fprintf(stderr, "server gone: %s\n", e.msg);
    gn_dev_close(&d);

    /* Bad options: the section and the key. */
    s = fx_server(&f, rtu, "det_axis1", where, sizeof where);
    const gn_dev_opt bad1[] = {{"unit", "x"}};
    CHECK(fx_client(&f, &d, rtu, "det_axis1", where, bad1, 1, &e) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "test.ini:[device.det_axis1]: unit = 'x'"), "%s", e.msg);
    const gn_dev_opt bad2[] = {{"reg_position", "70000"}};
    CHECK(fx_client(&f, &d, rtu, "det_axis1", where, bad2, 1, &e) == GN_ERANGE);
    CHECK_MSG(strstr(e.msg, "test.ini:[device.det_axis1]: reg_position = 70000"), "%s", e.msg);
    const gn_dev_opt bad3[] = {{"reg_status", "1"}};
    CHECK(fx_client(&f, &d, rtu, "det_axis1", where, bad3, 1, &e) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "overlaps"), "%s", e.msg);
    const gn_dev_opt bad4[] = {{"speed", "3"}};
    CHECK(fx_client(&f, &d, rtu, "det_axis1", where, bad4, 1, &e) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "unknown option 'speed'"), "%s", e.msg);
    if (rtu) { /* on a serial line nobody answers unit 2 (TCP servers ignore the unit) */
        const gn_dev_opt bad5[] = {{"unit", "2"}};
        CHECK_MSG(fx_client(&f, &d, rtu, "det_axis1", where, bad5, 1, &e) == 0, "%s", e.msg);
        gn_err_clear(&e);
        CHECK(gn_axis_status_get(&d, &st, &e) == GN_EIO);
        CHECK_MSG(strstr(e.msg, "timed out"), "%s", e.msg);
        gn_dev_close(&d);
    }
    gn_wire_modbus_stop(s);
    fx_close(&f);
}

int main(void)
{
    faults(0);
    faults(1);
    return check_done("test_modbus_faults");
}
