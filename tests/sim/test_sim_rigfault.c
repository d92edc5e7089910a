/* test_sim_rigfault.c — faults during a real scan through the whole stack (rig, routes,
 * instrument tracks, sim drivers): each injected fault ends the scan with an error that
 * names the device (saturation instead flags readings), and gn_instr_safe then leaves
 * the simulated instrument safe: axes still, shutter closed, lamp in standby. */
#include "check.h"
#include "sim.h"

#include <string.h>

typedef struct tally {
    long long n, saturated;
} tally;

static int count(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    (void)e;
    tally *t = ctx;
    for (size_t k = 0; k < n; k++)
        t->saturated += (r[k].flags & GN_READ_SATURATED) != 0;
    t->n += (long long)n;
    return 0;
}

static void one(gn_fault_kind kind, const char *device, const char *expect)
{
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    cfg.nfaults = 1;
    cfg.faults[0] = (gn_sim_fault){.kind = kind, .at = 1700, .prob = 1, .once = 0};
    snprintf(cfg.faults[0].device, sizeof cfg.faults[0].device, "%s", device);
    gn_err e;
    gn_err_clear(&e);
    gn_sim_sample *sample = gn_sim_sample_new();
    gn_clock *clk = gn_clock_virtual_new(0);
    gn_sim_rig rig;
    CHECK(gn_sim_sample_ready(sample, &e) == 0);
    CHECK(gn_sim_rig_open(&rig, &cfg, sample, clk, &e) == 0);
    double dark;
    gn_detector_cfg dc = {.gain = -1, .integ = 1e-3, .rate_hz = 1000};
    CHECK(gn_instr_prepare(&rig.instr, &dc, 50, &dark, &e) == 0);
    CHECK(gn_clock_now(clk) < 1700);
    gn_scan_cfg sc;
    gn_scan_cfg_default(&sc);
    gn_scan s;
    CHECK(gn_scan_build(&s, &sc, &cfg.model, 30, 0, 'r', &e) == 0);
    tally t = {0, 0};
    int rc = gn_instr_run_scan(&rig.instr, &cfg.model.reach, &s, count, &t, &e);
    if (kind == GN_FAULT_SATURATE) {
        CHECK_MSG(t.saturated > 0, "saturate on %s: no saturated reading (rc %d: %s)", device,
                  rc, e.msg);
    } else {
        CHECK_MSG(rc != 0 && strstr(e.msg, expect) != NULL, "fault %d on %s: rc %d, '%s'",
                  (int)kind, device, rc, e.msg);
    }
    gn_err se;
    gn_err_clear(&se);
    int src = gn_instr_safe(&rig.instr, &se);
    /* A device that is gone cannot take commands; the rest must still get safe. */
    if (kind != GN_FAULT_GONE)
        CHECK_MSG(src == 0, "safe state after fault %d: %s", (int)kind, se.msg);
    gn_clock_sleep_until(clk, gn_clock_now(clk) + 5); /* decelerations, shutter stroke */
    char why[128] = "";
    CHECK_MSG(gn_sim_world_safe(rig.world, why, sizeof why), "fault %d on %s: not safe: %s",
              (int)kind, device, why);
    gn_scan_free(&s);
    gn_sim_rig_close(&rig);
    gn_sim_sample_free(sample);
    gn_clock_free(clk);
}

int main(void)
{
    one(GN_FAULT_STALL, "det_axis1", "det_axis1");
    one(GN_FAULT_TIMEOUT, "detector", "detector");
    one(GN_FAULT_LAMP, "source", "source");
    one(GN_FAULT_GARBAGE, "detector", "detector");
    one(GN_FAULT_GARBAGE, "monitor", "monitor");
    one(GN_FAULT_GONE, "det_axis2", "det_axis2");
    one(GN_FAULT_GONE, "shutter", "shutter");
    one(GN_FAULT_SATURATE, "detector", "detector");
    return check_done("test_sim_rigfault");
}
