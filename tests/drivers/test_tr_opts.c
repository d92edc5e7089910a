/* test_tr_opts.c — gn_tr_cfg_from_dev on device sections written by hand: every port
 * form (tcp, serial path, serial by USB id with and without serial number, tty, fd),
 * the link options and their defaults, and malformed values, each error naming the
 * section and the key. */
#include "check.h"
#include "drivers.h"

static int parse(gn_tr_cfg *t, gn_err *e, const char *port, const char *k1, const char *v1,
                 const char *k2, const char *v2)
{
    gn_dev_opt o[3];
    size_t n = 0;
    if (port)
        o[n++] = (gn_dev_opt){"port", port};
    if (k1)
        o[n++] = (gn_dev_opt){k1, v1};
    if (k2)
        o[n++] = (gn_dev_opt){k2, v2};
    gn_dev_config dc = {.name = "lamp",
                        .driver = "serial",
                        .opts = o,
                        .nopts = n,
                        .where = "goniod.ini:[device.lamp]"};
    gn_err_clear(e);
    return gn_tr_cfg_from_dev(t, &dc, "crlf", e);
}

/* A malformed value: GN_EINVAL or GN_ERANGE naming the section and the text given. */
static void bad(const char *port, const char *k, const char *v, const char *expect)
{
    gn_tr_cfg t;
    gn_err e;
    int rc = parse(&t, &e, port, k, v, NULL, NULL);
    CHECK_MSG(rc == GN_EINVAL || rc == GN_ERANGE, "%s %s=%s: rc %d", port, k ? k : "", v ? v : "",
              rc);
    CHECK_MSG(strstr(e.msg, "goniod.ini:[device.lamp]") && strstr(e.msg, expect), "%s", e.msg);
}

int main(void)
{
    gn_tr_cfg t;
    gn_err e;
    CHECK(parse(&t, &e, "tcp:10.0.0.7:5025", NULL, NULL, NULL, NULL) == 0);
    CHECK(t.kind == GN_TR_TCP && strcmp(t.host, "10.0.0.7") == 0 && t.port == 5025);
    CHECK(t.baud == 9600 && t.timeout == 1.0 && t.pace == 0 && t.retries == 2);
    CHECK(strcmp(t.eol, "\r\n") == 0); /* the caller's default */
    CHECK(parse(&t, &e, "serial:/dev/ttyUSB3", "baud", "115200", "eol", "cr") == 0);
    CHECK(t.kind == GN_TR_SERIAL && strcmp(t.path, "/dev/ttyUSB3") == 0 && t.baud == 115200);
    CHECK(strcmp(t.eol, "\r") == 0);
    CHECK(parse(&t, &e, "serial:usb:0403:6001", NULL, NULL, NULL, NULL) == 0);
    CHECK(t.kind == GN_TR_SERIAL && !t.path[0] && t.usb_vid == 0x0403 && t.usb_pid == 0x6001 &&
          !t.usb_serial[0]);
    CHECK(parse(&t, &e, "serial:usb:1a86:7523:A5XK3RJT", "timeout", "0.25", NULL, NULL) == 0);
    CHECK(t.usb_vid == 0x1a86 && t.usb_pid == 0x7523 && strcmp(t.usb_serial, "A5XK3RJT") == 0);
    CHECK(t.timeout == 0.25);
    CHECK(parse(&t, &e, "tty:/tmp/lamp.pty", "pace", "0.05", "retries", "0") == 0);
    CHECK(t.kind == GN_TR_TTY && strcmp(t.path, "/tmp/lamp.pty") == 0 && t.pace == 0.05 &&
          t.retries == 0);
    CHECK(parse(&t, &e, "fd:7", "eol", "lf", NULL, NULL) == 0);
    CHECK(t.kind == GN_TR_FD && t.fd == 7 && !t.own_fd && strcmp(t.eol, "\n") == 0);

    bad(NULL, NULL, NULL, "port: missing");
    bad("tcp:host", NULL, NULL, "port = 'tcp:host'");
    bad("tcp:host:0", NULL, NULL, "port = 'tcp:host:0'");
    bad("tcp:host:70000", NULL, NULL, "port = 'tcp:host:70000'");
    bad("tcp::5025", NULL, NULL, "port = 'tcp::5025'");
    bad("serial:usb:0403", NULL, NULL, "serial:usb:VID:PID");
    bad("serial:usb:0403:xyz", NULL, NULL, "hex");
    bad("serial:usb:0403:6001:", NULL, NULL, "serial number");
    bad("serial:ttyUSB0", NULL, NULL, "absolute");
    bad("fd:x", NULL, NULL, "fd:N");
    bad("com3", NULL, NULL, "port = 'com3'");
    bad("tcp:h:1", "baud", "fast", "baud = 'fast'");
    bad("tcp:h:1", "timeout", "0", "timeout = 0");
    bad("tcp:h:1", "timeout", "soon", "timeout = 'soon'");
    bad("tcp:h:1", "pace", "-1", "pace = -1");
    bad("tcp:h:1", "retries", "many", "retries = 'many'");
    bad("tcp:h:1", "eol", "nl", "eol = 'nl'");
    return check_done("test_tr_opts");
}
