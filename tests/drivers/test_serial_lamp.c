/* test_serial_lamp.c — the "serial" source (SCPI lamp supply) against its line simulator
 * in front of sim-source: on → ON and, after the simulated warm-up, WARM (the world's
 * lamp output within its band of the setpoint); a power setpoint reaches the world; an
 * out-of-range current comes back from the error queue; an unknown command lands in the
 * queue as -113; every injected fault is a clear error (or a retry) and the next call
 * works; bad options name the section and key. */
#include "serial_rig.h"

static int status(rig *r, gn_source_status *st, gn_err *e)
{
    gn_err_clear(e);
    return gn_source_status_get(&r->dev, st, e);
}

/* Poll until WARM (at most 60 simulated s): 1 if it came. */
static int wait_warm(rig *r)
{
    gn_source_status st;
    gn_err e;
    for (int k = 0; k < 600; k++) {
        if (status(r, &st, &e) == 0 && (st.flags & GN_SOURCE_WARM))
            return 1;
        rig_sleep(r, 0.1);
    }
    return 0;
}

int main(void)
{
    rig r;
    gn_err e;
    gn_source_status st;
    if (rig_new(&r, "source", "scpi-lamp"))
        return 1;
    const char *kv[] = {"current_nominal", "8", "protocol", "scpi-lamp", NULL};
    CHECK_MSG(rig_open(&r, &r.dev, GN_DEV_SOURCE, "source", r.port, &e, kv) == 0, "%s", e.msg);

    /* Off at power-up. */
    CHECK_MSG(status(&r, &st, &e) == 0, "%s", e.msg);
    CHECK(!(st.flags & GN_SOURCE_ON));
    CHECK(rig_lamp(&r) == 0);

    /* On: ON at once, WARM only after the warm-up. */
    gn_err_clear(&e);
    CHECK_MSG(gn_source_on(&r.dev, 1, &e) == 0, "%s", e.msg);
    CHECK_MSG(status(&r, &st, &e) == 0, "%s", e.msg);
    CHECK(st.flags & GN_SOURCE_ON);
    CHECK(!(st.flags & GN_SOURCE_WARM));
    CHECK(wait_warm(&r));
    double out = rig_lamp(&r);
    CHECK_NEAR(out, 1.0, 0, 0.006); /* warm band 0.005 */
    CHECK(status(&r, &st, &e) == 0);
    CHECK_NEAR(st.power, rig_lamp(&r), 0, 0.003);
    CHECK(st.on_for > 0);

    /* Power setpoint 0.6 → CURR 4.8 → the world's lamp settles at 0.6. */
    gn_err_clear(&e);
    CHECK_MSG(gn_source_power(&r.dev, 0.6, &e) == 0, "%s", e.msg);
    rig_sleep(&r, 0.05);
    CHECK(wait_warm(&r));
    CHECK_NEAR(rig_lamp(&r), 0.6, 0, 0.006);

    /* Out of range: 1.5 × 8 A = 12 A, refused by the supply's error queue. */
    gn_err_clear(&e);
    CHECK(gn_source_power(&r.dev, 1.5, &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "device source (serial)") && strstr(e.msg, "'CURR 12'") &&
                  strstr(e.msg, "-222") && strstr(e.msg, "Data out of range"),
              "%s", e.msg);
    CHECK_NEAR(rig_lamp(&r), 0.6, 0, 0.006);

    /* Unknown command, over a raw transport to the same simulator: -113 in the queue. */
    gn_tr_cfg tc = {.kind = GN_TR_TCP, .port = gn_wire_line_port(r.line), .timeout = 0.2};
    snprintf(tc.host, sizeof tc.host, "127.0.0.1");
    gn_tr *raw = NULL;
    char line[128];
    gn_err_clear(&e);
    gn_dev_close(&r.dev); /* one client at a time */
    CHECK_MSG(gn_tr_open(&raw, &tc, "raw", &e) == 0, "%s", e.msg);
    if (raw) {
        CHECK(gn_tr_send_line(raw, "FOO:BAR 1", &e) == 0);
        CHECK(gn_tr_query(raw, "SYST:ERR?", line, sizeof line, &e) == 0);
        CHECK_MSG(strcmp(line, "-113,\"Undefined header\"") == 0, "%s", line);
        CHECK(gn_tr_query(raw, "SYST:ERR?", line, sizeof line, &e) == 0);
        CHECK(strcmp(line, "0,\"No error\"") == 0);
        CHECK(gn_tr_query(raw, "MEAS:VOLT?", line, sizeof line, &e) == 0);
        gn_tr_close(raw);
    }
    CHECK_MSG(rig_open(&r, &r.dev, GN_DEV_SOURCE, "source", r.port, &e, NULL) == 0, "%s", e.msg);

    /* Faults on the next reply; each time the following call works again. */
    static const struct {
        gn_wire_fault f;
        int rc;
        const char *text;
    } faults[] = {{GN_WF_SILENCE, GN_EIO, "no reply"},
                  {GN_WF_GARBAGE, GN_EFORMAT, "garbage"},
                  {GN_WF_PARTIAL, GN_EIO, "partial line"},
                  {GN_WF_DROP, 0, NULL}};
    for (size_t k = 0; k < sizeof faults / sizeof faults[0]; k++) {
        unsigned long before = gn_wire_line_requests(r.line);
        CHECK(gn_wire_line_inject(r.line, faults[k].f, 1, &e) == 0);
        int rc = status(&r, &st, &e);
        CHECK_MSG(rc == faults[k].rc, "fault %d: rc %d: %s", (int)faults[k].f, rc, e.msg);
        if (faults[k].text)
            CHECK_MSG(strstr(e.msg, "device source (serial): status: 'OUTP?'") &&
                          strstr(e.msg, faults[k].text),
                      "%s", e.msg);
        else /* DROP: reconnected and asked again, so the simulator saw one more line */
            CHECK(gn_wire_line_requests(r.line) - before == 4);
        CHECK_MSG(status(&r, &st, &e) == 0, "after fault %d: %s", (int)faults[k].f, e.msg);
        CHECK(st.flags & GN_SOURCE_ON);
    }

    /* Off. */
    gn_err_clear(&e);
    CHECK(gn_source_on(&r.dev, 0, &e) == 0);
    CHECK(rig_lamp(&r) == 0);

    /* Bad options name the section and the key. */
    gn_dev bad;
    CHECK(rig_open(&r, &bad, GN_DEV_SOURCE, "source", "tcp:host", &e, NULL) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "test:[device.source]") && strstr(e.msg, "port = 'tcp:host'"), "%s",
              e.msg);
    const char *badp[] = {"protocol", "x", NULL};
    CHECK(rig_open(&r, &bad, GN_DEV_SOURCE, "source", r.port, &e, badp) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "test:[device.source]") && strstr(e.msg, "protocol = 'x'"), "%s",
              e.msg);
    const char *badk[] = {"colour", "blue", NULL};
    CHECK(rig_open(&r, &bad, GN_DEV_SOURCE, "source", r.port, &e, badk) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "'colour'") != NULL, "%s", e.msg);
    const char *bade[] = {"eol", "lfcr", NULL};
    CHECK(rig_open(&r, &bad, GN_DEV_SOURCE, "source", r.port, &e, bade) == GN_EINVAL);
    CHECK_MSG(strstr(e.msg, "eol = 'lfcr'") != NULL, "%s", e.msg);
    rig_free(&r);

    /* A lamp that fails on its first status query after switch-on: FAULT reaches the
     * driver's status (the sequencer suspends on it), never WARM, output 0. */
    gn_sim_config c;
    rig_config(&c);
    c.faults[c.nfaults++] = (gn_sim_fault){GN_FAULT_LAMP, "source", 0, 1, 1};
    if (rig_new_cfg(&r, "source", "scpi-lamp", &c))
        return 1;
    CHECK_MSG(rig_open(&r, &r.dev, GN_DEV_SOURCE, "source", r.port, &e, NULL) == 0, "%s", e.msg);
    CHECK(gn_source_on(&r.dev, 1, &e) == 0);
    rig_sleep(&r, 1.0);
    CHECK_MSG(status(&r, &st, &e) == 0, "%s", e.msg);
    CHECK((st.flags & GN_SOURCE_FAULT) && !(st.flags & GN_SOURCE_WARM));
    CHECK(rig_lamp(&r) == 0);
    CHECK(st.power == 0);
    rig_free(&r);
    return check_done("test_serial_lamp");
}
