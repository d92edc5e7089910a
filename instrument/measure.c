/* measure.c — measuring on an instrument with the sim's planning knowledge: get ready
 * (lamp on and warm, axes homed, a dark reading) and run a built scan track by track
 * along collision-free routes. Backend-neutral in what it drives (gn_instr), so goniod's
 * steps and `gonio sim` share it. */
#include "instrument_int.h"

#include <math.h>

int gn_instr_prepare(gn_instr *in, const gn_detector_cfg *dc, long dark_reads, double *dark,
                   gn_err *e)
{
    int rc;
    in->rate_hz = dc->rate_hz;
    if ((rc = gn_detector_configure(&in->detector, dc, e)) ||
        (rc = gn_source_on(&in->source, 1, e)) || (rc = gn_source_power(&in->source, 1.0, e)) ||
        (rc = gn_instr_home(in, e)))
        return rc;
    double t_give_up = gn_clock_now(in->clk) + 7200;
    for (;;) {
        gn_source_status st;
        if ((rc = gn_source_status_get(&in->source, &st, e)))
            return rc;
        if (st.flags & GN_SOURCE_WARM)
            break;
        if (st.flags & GN_SOURCE_FAULT)
            return gn_err_set(e, GN_ESOURCE, "device %s: lamp failed during warm-up",
                              in->source.name);
        if (gn_clock_now(in->clk) > t_give_up)
            return gn_err_set(e, GN_EIO, "device %s: not warm after 2 h", in->source.name);
        gn_clock_sleep_until(in->clk, gn_clock_now(in->clk) + 1.0);
    }
    return gn_instr_dark(in, dark_reads, dark, e);
}

int gn_instr_dark(gn_instr *in, long reads, double *dark, gn_err *e)
{
    int rc = gn_shutter_open(&in->shutter, 0, e);
    double sum = 0;
    for (long k = 0; k < reads && !rc; k++) {
        gn_reading r;
        if (!(rc = gn_instr_read(in, &r, e)))
            sum += r.value;
    }
    if (!rc)
        *dark = reads > 0 ? sum / (double)reads : 0;
    return rc ? rc : gn_shutter_open(&in->shutter, 1, e);
}

int gn_instr_beam_ok(gn_instr *in, int reopen, gn_err *e)
{
    gn_source_status st;
    int open = 0;
    int rc = gn_source_status_get(&in->source, &st, e);
    if (!rc && (st.flags & GN_SOURCE_FAULT))
        rc = gn_err_set(e, GN_ESOURCE, "device %s (%s): lamp failed (output %.3g)", in->source.name,
                        in->source.drv->name, st.power);
    if (!rc && !(rc = gn_shutter_state(&in->shutter, &open, e)) && !open)
        rc = reopen ? gn_shutter_open(&in->shutter, 1, e)
                    : gn_err_set(e, GN_EIO, "device %s (%s): shutter closed during the scan",
                                 in->shutter.name, in->shutter.drv->name);
    return rc;
}

int gn_instr_run_scan(gn_instr *in, const gn_reach_cfg *r, const gn_scan *s, gn_reading_fn fn,
                    void *ctx, gn_err *e)
{
    int rc = 0;
    for (size_t t = 0; t < s->ntrack && !rc; t++) {
        const gn_scan_track *tr = &s->track[t];
        if ((rc = gn_instr_beam_ok(in, 0, e)))
            break;
        rc = gn_goto(in, r, s->way[tr->first], e);
        if (!rc)
            rc = gn_instr_track(in, (const double(*)[4])s->way + tr->first, tr->n, tr->dt, fn,
                                ctx, e);
    }
    return rc ? rc : gn_instr_beam_ok(in, 0, e);
}
