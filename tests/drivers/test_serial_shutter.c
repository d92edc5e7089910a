/* test_serial_shutter.c — the "serial" shutter against its line simulator in front of
 * sim-shutter, over TCP and over a pty pair (tty transport): open and close match the
 * world's transmission (gn_sim_shutter_transmission), STATE? agrees, an injected fault
 * on STATE? is a clear error and the next call works, an unknown command answers ERR. */
#include "serial_rig.h"

#include <unistd.h>

static void cycle(rig *r, gn_dev *d, const char *what)
{
    gn_err e;
    int open = -1;
    gn_err_clear(&e);
    CHECK_MSG(gn_shutter_open(d, 1, &e) == 0, "%s: %s", what, e.msg);
    CHECK(rig_transmission(r) == 1);
    CHECK(gn_shutter_state(d, &open, &e) == 0 && open == 1);
    gn_err_clear(&e);
    CHECK_MSG(gn_shutter_open(d, 0, &e) == 0, "%s: %s", what, e.msg);
    CHECK(rig_transmission(r) == 0);
    CHECK(gn_shutter_state(d, &open, &e) == 0 && open == 0);
}

int main(void)
{
    rig r;
    gn_err e;
    int open;
    if (rig_new(&r, "shutter", "shutter"))
        return 1;
    CHECK_MSG(rig_open(&r, &r.dev, GN_DEV_SHUTTER, "shutter", r.port, &e, NULL) == 0, "%s", e.msg);
    CHECK(gn_shutter_state(&r.dev, &open, &e) == 0 && open == 0);
    CHECK(rig_transmission(&r) == 0);
    cycle(&r, &r.dev, "tcp");

    /* A silent STATE? reply: the error names device, op and command; then it works. */
    CHECK(gn_wire_line_inject(r.line, GN_WF_SILENCE, 1, &e) == 0);
    gn_err_clear(&e);
    CHECK(gn_shutter_state(&r.dev, &open, &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "device shutter (serial): state: 'STATE?'") && strstr(e.msg, "timeout"),
              "%s", e.msg);
    CHECK(gn_shutter_state(&r.dev, &open, &e) == 0 && open == 0);
    /* Garbage while set_open waits: an error, the shutter itself still moved. */
    CHECK(gn_wire_line_inject(r.line, GN_WF_GARBAGE, 1, &e) == 0);
    gn_err_clear(&e);
    CHECK(gn_shutter_open(&r.dev, 1, &e) == GN_EFORMAT);
    CHECK_MSG(strstr(e.msg, "'STATE?'") && strstr(e.msg, "garbage"), "%s", e.msg);
    CHECK(gn_shutter_state(&r.dev, &open, &e) == 0 && open == 1);
    gn_err_clear(&e);
    CHECK(gn_shutter_open(&r.dev, 0, &e) == 0);
    gn_dev_close(&r.dev);

    /* Unknown command: an ERR line. */
    gn_tr_cfg tc = {.kind = GN_TR_TCP, .port = gn_wire_line_port(r.line), .timeout = 0.2};
    snprintf(tc.host, sizeof tc.host, "127.0.0.1");
    gn_tr *raw = NULL;
    char line[128];
    gn_err_clear(&e);
    CHECK_MSG(gn_tr_open(&raw, &tc, "raw", &e) == 0, "%s", e.msg);
    if (raw) {
        CHECK(gn_tr_query(raw, "WOBBLE", line, sizeof line, &e) == 0);
        CHECK_MSG(strcmp(line, "ERR unknown command 'WOBBLE'") == 0, "%s", line);
        CHECK(gn_tr_query(raw, "ERR?", line, sizeof line, &e) == 0 && strcmp(line, "0") == 0);
        gn_tr_close(raw);
    }

    /* The same shutter over a pty pair, through the tty transport. */
    gn_wire_line *pty = NULL;
    const char *link = GN_BINARY_DIR "/test_serial_shutter.pty";
    gn_err_clear(&e);
    CHECK_MSG(gn_wire_line_pty(&pty, r.w, "shutter", "shutter", link, &e) == 0, "%s", e.msg);
    if (pty) {
        CHECK(strcmp(gn_wire_line_path(pty), link) == 0);
        CHECK(gn_wire_line_inject(pty, GN_WF_DROP, 1, &e) == GN_EINVAL);
        char port[256];
        snprintf(port, sizeof port, "tty:%s", link);
        gn_dev d;
        const char *kv[] = {"baud", "115200", "eol", "crlf", NULL};
        CHECK_MSG(rig_open(&r, &d, GN_DEV_SHUTTER, "shutter", port, &e, kv) == 0, "%s", e.msg);
        if (d.drv) {
            cycle(&r, &d, "pty");
            CHECK(gn_wire_line_requests(pty) >= 6);
            gn_dev_close(&d);
        }
        gn_wire_line_stop(pty);
        CHECK(access(link, F_OK) != 0); /* the symlink goes with the simulator */
    }
    rig_free(&r);
    return check_done("test_serial_shutter");
}
