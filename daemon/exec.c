/* exec.c — one compiled step on an instrument: warm-up, homing, a dark, a reference, or
 * an on-the-fly track along a collision-free route. The sequencer (goniod) and `gonio sim
 * --plan` run programs through this one function, so both measure exactly the same way. */
#include "daemon_int.h"

#include <math.h>
#include <stdio.h>

typedef struct track_ctx {
    const gn_exec_sink *sink;
    int scan;
} track_ctx;

static int on_track(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    track_ctx *t = ctx;
    if (t->sink->stop && t->sink->stop(t->sink->ctx))
        return gn_err_set(e, GN_ECANCELED, "step interrupted");
    return t->sink->primary ? t->sink->primary(t->sink->ctx, t->scan, r, n, e) : 0;
}

/* `reads` stop-and-go readings delivered one by one to fn. */
static int reads(gn_instr *in, long nreads, const gn_exec_sink *sink,
                 int (*fn)(void *, const gn_reading *, size_t, gn_err *), gn_err *e)
{
    for (long k = 0; k < nreads; k++) {
        if (sink->stop && sink->stop(sink->ctx))
            return gn_err_set(e, GN_ECANCELED, "step interrupted");
        gn_reading r;
        int rc = gn_instr_read(in, &r, e);
        if (!rc && fn)
            rc = fn(sink->ctx, &r, 1, e);
        if (rc)
            return rc;
    }
    return 0;
}

static int warmup(gn_instr *in, const gn_plan *p, const gn_exec_sink *sink, gn_err *e)
{
    gn_detector_cfg dc = p->detector;
    in->rate_hz = dc.rate_hz;
    int rc;
    if ((rc = gn_detector_configure(&in->detector, &dc, e)) ||
        (rc = gn_source_on(&in->source, 1, e)) || (rc = gn_source_power(&in->source, 1.0, e)))
        return rc;
    double give_up = gn_clock_now(in->clk) + fmax(7200, 2 * p->warmup_s);
    for (;;) {
        gn_source_status st;
        if ((rc = gn_source_status_get(&in->source, &st, e)))
            return rc;
        if (st.flags & GN_SOURCE_FAULT)
            return gn_err_set(e, GN_ESOURCE, "device %s (%s): lamp failed during warm-up",
                              in->source.name, in->source.drv->name);
        if ((st.flags & GN_SOURCE_WARM) && st.on_for >= p->warmup_s)
            return 0;
        if (gn_clock_now(in->clk) > give_up)
            return gn_err_set(e, GN_EIO, "device %s (%s): not warm after %.0f s", in->source.name,
                              in->source.drv->name, st.on_for);
        if (sink->stop && sink->stop(sink->ctx))
            return gn_err_set(e, GN_ECANCELED, "warm-up interrupted");
        gn_clock_sleep_until(in->clk, gn_clock_now(in->clk) + 1.0);
    }
}

/* A dark: the shutter closed, `reads` readings at every gain range of the detector (a
 * normaliser subtracts the dark of the range a sample was read in, never another's),
 * then the plan's own detector setting again. */
static int dark(gn_instr *in, const gn_instr_model *instr, const gn_plan *p,
                const gn_exec_sink *sink, gn_err *e)
{
    int rc = gn_shutter_open(&in->shutter, 0, e);
    int ngains = instr->det.ngains > 0 ? instr->det.ngains : 1;
    for (int g = 0; g < ngains && !rc; g++) {
        gn_detector_cfg dc = p->detector;
        dc.gain = g;
        if (!(rc = gn_detector_configure(&in->detector, &dc, e)))
            rc = reads(in, p->dark.reads, sink, sink->dark, e);
    }
    int rc2 = gn_detector_configure(&in->detector, &p->detector, rc ? NULL : e);
    if (!rc)
        rc = rc2;
    return rc ? rc : gn_shutter_open(&in->shutter, 1, e);
}

int gn_exec_step(gn_instr *in, const gn_instr_model *instr, const gn_plan *p,
                 const gn_program *g, size_t k, const gn_exec_sink *sink, gn_err *e)
{
    if (k >= g->nstep)
        return gn_err_set(e, GN_EINVAL, "step %zu of %zu", k, g->nstep);
    const gn_step *s = &g->step[k];
    int rc;
    switch (s->kind) {
    case GN_STEP_WARMUP:
        return warmup(in, p, sink, e);
    case GN_STEP_HOME:
        return gn_instr_home(in, e);
    case GN_STEP_DARK:
        return dark(in, instr, p, sink, e);
    case GN_STEP_REFERENCE:
        return gn_exec_beam_scan(in, instr, p, sink, e);
    case GN_STEP_TRACK: {
        const gn_scan *sc = &g->scan[s->scan].scan;
        const gn_scan_track *tr = &sc->track[s->track];
        if ((rc = gn_instr_beam_ok(in, 1, e)) || (rc = gn_goto(in, &instr->reach, sc->way[tr->first], e)))
            return rc;
        track_ctx tc = {sink, s->scan};
        return gn_instr_track(in, (const double(*)[4])sc->way + tr->first, tr->n, tr->dt,
                              on_track, &tc, e);
    }
    }
    return gn_err_set(e, GN_EINVAL, "step %zu: unknown kind %d", k, (int)s->kind);
}

void gn_exec_describe(const gn_plan *p, const gn_program *g, size_t k, char *buf, size_t n)
{
    if (k >= g->nstep) {
        snprintf(buf, n, "end of program");
        return;
    }
    const gn_step *s = &g->step[k];
    if (s->kind != GN_STEP_TRACK) {
        snprintf(buf, n, "%s", gn_step_kind_name(s->kind));
        return;
    }
    const gn_prog_scan *ps = &g->scan[s->scan];
    snprintf(buf, n, "track %zu/%zu of %g,%g %c", s->track + 1, ps->scan.ntrack,
             p->incident[ps->incident][0], p->incident[ps->incident][1], ps->hemisphere);
}
