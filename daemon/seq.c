/* seq.c — the sequencer thread: runs the current program step by step on the instrument,
 * pushing samples to the writer and a checkpoint after every completed step; obeys
 * pause (deferred: after the step; immediate: interrupt it), resume and abort; suspends
 * on faults as the plan says (safe state, wait, re-home, re-reference, dark, measure the
 * interrupted step again) and ends done, failed or aborted in the safe state. */
#include "core_int.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* ---- the sink: readings → writer messages --------------------------------------------- */

static int push_readings(gn_core *c, int64_t stream, int primary, const gn_reading *r, size_t n,
                         gn_err *e)
{
    for (size_t k = 0; k < n; k++) {
        gn_wq_msg m = {.kind = GN_WQ_SAMPLE};
        gn_sample *s = &m.s;
        gn_sample_init(s);
        s->stream = stream;
        s->t = r[k].t;
        gn_angles a;
        gn_geom_to_sample(r[k].ax, &a);
        s->theta = a.theta_o;
        s->phi = a.phi_o;
        s->v[0] = r[k].value;
        for (int j = 0; j < 4; j++)
            s->ax[j] = r[k].ax[j];
        s->gain = r[k].gain;
        s->integ = r[k].integ;
        s->monitor = r[k].monitor;
        if (r[k].flags & GN_READ_SATURATED) {
            s->flags |= GN_SAMPLE_SATURATED;
            c->step_saturated += primary;
        }
        if (isfinite(r[k].monitor))
            c->last_monitor = r[k].monitor;
        if (primary && c->flag_next) {
            s->flags |= GN_SAMPLE_AFTER_RESUME;
            c->flag_next = 0;
        }
        if (gn_wq_push(c->wq, &m))
            return gn_wq_failed(c->wq, e), GN_EDB;
        if (primary)
            c->step_samples++;
    }
    return 0;
}

static int sink_primary(void *ctx, int scan, const gn_reading *r, size_t n, gn_err *e)
{
    gn_core *c = ctx;
    return push_readings(c, c->stream_primary[scan], 1, r, n, e);
}

static int sink_dark(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    gn_core *c = ctx;
    return push_readings(c, c->stream_dark, 0, r, n, e);
}

static int sink_ref(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    gn_core *c = ctx;
    for (size_t k = 0; k < n; k++)
        if (isfinite(r[k].monitor))
            c->ref_sum += r[k].monitor, c->ref_n++;
    return push_readings(c, c->stream_ref, 0, r, n, e);
}

static int sink_stop(void *ctx)
{
    gn_core *c = ctx;
    return __atomic_load_n(&c->quit, __ATOMIC_RELAXED) ||
           __atomic_load_n(&c->req, __ATOMIC_RELAXED) == REQ_PAUSE_NOW ||
           __atomic_load_n(&c->req, __ATOMIC_RELAXED) == REQ_ABORT;
}

/* ---- helpers (lock held unless noted) ------------------------------------------------------ */

static void safe_state(gn_core *c)
{
    gn_err e;
    gn_err_clear(&e);
    if (gn_instr_safe(&c->rig.instr, &e))
        gn_core_event(c, "safe_state_incomplete", NULL);
}

/* After an interrupted step: its samples go (committed or not), it runs again. */
static void discard_step(gn_core *c)
{
    gn_wq_msg m = {.kind = GN_WQ_DISCARD, .run = c->run};
    gn_wq_push(c->wq, &m);
    c->step_samples = 0; /* c->samples only counts completed steps */
}

/* Which fault class an error belongs to: the lamp's own device, or a lamp that failed
 * as seen from the beam path; everything else is a device fault. */
static int fault_class(const char *msg)
{
    if (strncmp(msg, "device " GN_INSTR_SOURCE " ", 7 + strlen(GN_INSTR_SOURCE) + 1) == 0 ||
        strstr(msg, "lamp failed"))
        return GN_FC_LAMP;
    return GN_FC_DEVICE;
}

static void json_str(char *buf, size_t n, const char *key, const char *val)
{
    json_t *o = json_pack("{s:s}", key, val);
    char *t = json_dumps(o, JSON_COMPACT);
    snprintf(buf, n, "%s", t ? t : "{}");
    free(t);
    json_decref(o);
}

/* Run one step with the lock released. */
static int run_step(gn_core *c, long k, gn_err *e)
{
    gn_exec_sink sink = {c, sink_primary, sink_dark, sink_ref, sink_stop};
    gn_exec_describe(&c->plan, &c->prog, (size_t)k, c->current, sizeof c->current);
    pthread_mutex_unlock(&c->mu);
    int rc = gn_exec_step(&c->rig.instr, &c->instr, &c->plan, &c->prog, (size_t)k, &sink, e);
    pthread_mutex_lock(&c->mu);
    return rc;
}

/* Re-home, warm the lamp if needed, a dark and a reference: before continuing after a
 * resume or a suspension. Runs the program's own kinds of step, outside the program. */
static int prepare(gn_core *c, gn_err *e)
{
    gn_program mini = c->prog;
    gn_step steps[4] = {{.kind = GN_STEP_WARMUP}, {.kind = GN_STEP_HOME},
                        {.kind = GN_STEP_DARK}, {.kind = GN_STEP_REFERENCE}};
    mini.step = steps;
    mini.nstep = 4;
    gn_exec_sink sink = {c, sink_primary, sink_dark, sink_ref, sink_stop};
    snprintf(c->current, sizeof c->current, "re-home, warm-up, dark, reference");
    pthread_mutex_unlock(&c->mu);
    int rc = 0;
    c->ref_sum = 0, c->ref_n = 0;
    for (size_t k = 0; k < 4 && !rc; k++)
        rc = gn_exec_step(&c->rig.instr, &c->instr, &c->plan, &mini, k, &sink, e);
    pthread_mutex_lock(&c->mu);
    if (!rc && c->ref_n > 0)
        c->ref_monitor = c->ref_sum / (double)c->ref_n;
    return rc;
}

static void wait_until_wall(gn_core *c, double unix_t)
{
    while (!c->quit && c->req == REQ_NONE && strcmp(c->state, GN_STATE_RUNNING) == 0) {
        struct timespec now;
        clock_gettime(CLOCK_REALTIME, &now);
        if ((double)now.tv_sec + 1e-9 * (double)now.tv_nsec >= unix_t)
            return;
        struct timespec ts = now;
        ts.tv_sec += 1;
        snprintf(c->current, sizeof c->current, "waiting for start_at");
        pthread_cond_timedwait(&c->cv, &c->mu, &ts);
    }
}

/* After a completed step: the lamp's output within the plan's band, the monitor within
 * its drift limit of the last reference, no saturated primary sample unless the plan
 * only flags them. Returns the fault class that trips (message in e), or -1. */
static int suspender(gn_core *c, gn_err *e)
{
    gn_source_status st;
    gn_err se;
    gn_err_clear(&se);
    if (gn_source_status_get(&c->rig.instr.source, &st, &se) == 0 && (st.flags & GN_SOURCE_ON) &&
        (st.flags & GN_SOURCE_WARM) && fabs(st.power - 1.0) > c->plan.lamp_band) {
        gn_err_set(e, GN_ERANGE, "device %s: lamp output %.4f outside 1 +- %g", GN_INSTR_SOURCE,
                   st.power, c->plan.lamp_band);
        return GN_FC_LAMP;
    }
    if (c->ref_monitor > 0 && c->last_monitor > 0 &&
        fabs(c->last_monitor / c->ref_monitor - 1.0) > c->plan.monitor_drift) {
        gn_err_set(e, GN_ERANGE, "device %s: drifted %.2f %% since the last reference (limit %g %%)",
                   GN_INSTR_MONITOR, 100 * (c->last_monitor / c->ref_monitor - 1.0),
                   100 * c->plan.monitor_drift);
        c->ref_monitor = 0; /* the re-reference sets it again */
        return GN_FC_DRIFT;
    }
    if (c->step_saturated > 0 && c->plan.on_fault[GN_FC_SATURATION] != GN_ACT_FLAG) {
        gn_err_set(e, GN_ERANGE, "device %s: %lld saturated readings in step %ld",
                   GN_INSTR_DETECTOR, c->step_saturated, c->step);
        return GN_FC_SATURATION;
    }
    return -1;
}

/* A step failed (fault class fc, message err): what the plan says for that class. The
 * step's samples are discarded first. Lock held. Returns 1 to retry the step. */
static int on_fault(gn_core *c, int fc, const gn_err *err)
{
    static const char *const kinds[GN_FC_N] = {"lamp_fault", "monitor_drift", "saturation",
                                               "device_fault"};
    discard_step(c);
    int act = c->plan.on_fault[fc];
    char detail[400];
    json_str(detail, sizeof detail, "error", err->msg);
    gn_core_event(c, kinds[fc], detail);
    if (act == GN_ACT_SKIP) {
        gn_wq_msg m = {.kind = GN_WQ_CHECKPOINT, .run = c->run, .step = c->step + 1};
        gn_wq_push(c->wq, &m);
        c->step++;
        gn_core_event(c, "step_skipped", detail);
        return 0;
    }
    if (act == GN_ACT_FAIL || act == GN_ACT_FLAG || c->retries >= c->cfg.max_retries) {
        safe_state(c);
        gn_core_transition(c, GN_STATE_FAILED, err->msg);
        return 0;
    }
    /* Suspend: safe state, wait, then prepare again and measure the step again. */
    safe_state(c);
    c->retries++;
    gn_core_transition(c, GN_STATE_SUSPENDED, err->msg);
    double until = gn_clock_now(c->clk) + c->cfg.suspend_retry_s;
    /* Wait in short slices so a pause, abort or SIGTERM is seen at once. */
    while (!c->quit && strcmp(c->state, GN_STATE_SUSPENDED) == 0 && gn_clock_now(c->clk) < until) {
        double t = fmin(until, gn_clock_now(c->clk) + 0.25);
        pthread_mutex_unlock(&c->mu);
        gn_clock_sleep_until(c->clk, t);
        pthread_mutex_lock(&c->mu);
    }
    if (strcmp(c->state, GN_STATE_SUSPENDED) != 0 || c->quit)
        return 0; /* paused or aborted meanwhile */
    c->prepare = 1;
    gn_core_transition(c, GN_STATE_RUNNING, "retry after suspension");
    return 1;
}

/* ---- the thread ------------------------------------------------------------------------------ */

void *gn_core_seq_main(void *arg)
{
    gn_core *c = arg;
    pthread_mutex_lock(&c->mu);
    while (!c->quit) {
        if (!c->have_run || strcmp(c->state, GN_STATE_RUNNING) != 0) {
            pthread_cond_wait(&c->cv, &c->mu);
            continue;
        }
        if (!isnan(c->start_at)) {
            wait_until_wall(c, c->start_at);
            if (c->quit || c->req != REQ_NONE || strcmp(c->state, GN_STATE_RUNNING) != 0)
                goto requests;
            c->start_at = NAN;
            c->t_resume = gn_clock_now(c->clk);
        }
        gn_err e;
        gn_err_clear(&e);
        int rc = 0;
        if (c->prepare) {
            c->step_samples = 0;
            rc = prepare(c, &e);
            if (!rc) {
                c->prepare = 0;
                c->flag_next = 1;
                gn_core_event(c, "prepared", NULL);
            }
        }
        if (!rc && (size_t)c->step < c->prog.nstep) {
            c->step_samples = 0;
            c->step_saturated = 0;
            int is_ref = c->prog.step[c->step].kind == GN_STEP_REFERENCE;
            if (is_ref)
                c->ref_sum = 0, c->ref_n = 0;
            rc = run_step(c, c->step, &e);
            if (!rc && is_ref && c->ref_n > 0)
                c->ref_monitor = c->ref_sum / (double)c->ref_n;
            int fc = rc ? -1 : suspender(c, &e);
            if (fc >= 0 && c->plan.on_fault[fc] == GN_ACT_FLAG) { /* noted, step kept */
                char detail[400];
                json_str(detail, sizeof detail, "error", e.msg);
                gn_core_event(c, fc == GN_FC_LAMP ? "lamp_out_of_band" : "monitor_drift", detail);
                gn_err_clear(&e);
                fc = -1;
            }
            if (fc >= 0) {
                on_fault(c, fc, &e);
                continue;
            }
            if (!rc && c->last_monitor > 0) { /* the monitor's time series, one per step */
                gn_wq_msg mm = {.kind = GN_WQ_SAMPLE};
                gn_sample_init(&mm.s);
                mm.s.stream = c->stream_mon;
                mm.s.t = gn_clock_now(c->clk);
                mm.s.v[0] = c->last_monitor;
                mm.s.monitor = c->last_monitor;
                gn_wq_push(c->wq, &mm);
            }
            if (!rc) {
                gn_wq_msg m = {.kind = GN_WQ_CHECKPOINT, .run = c->run, .step = c->step + 1};
                gn_wq_push(c->wq, &m);
                c->step++;
                c->samples += c->step_samples;
                c->step_samples = 0;
                c->retries = 0;
                gn_core_progress(c, 0);
            }
        }
        if (rc == GN_ECANCELED) {
            discard_step(c);
        } else if (rc) {
            if (gn_wq_failed(c->wq, &e)) {
                safe_state(c);
                gn_core_transition(c, GN_STATE_FAILED, e.msg);
            } else {
                on_fault(c, fault_class(e.msg), &e);
            }
            continue;
        }
    requests:
        if (c->quit)
            break;
        if (c->req == REQ_ABORT) {
            c->req = REQ_NONE;
            safe_state(c);
            gn_core_transition(c, GN_STATE_ABORTED, "aborted");
        } else if (c->req == REQ_PAUSE || c->req == REQ_PAUSE_NOW) {
            int now = c->req == REQ_PAUSE_NOW;
            c->req = REQ_NONE;
            gn_err ign;
            gn_err_clear(&ign);
            gn_shutter_open(&c->rig.instr.shutter, 0, &ign); /* lamp stays warm */
            gn_core_transition(c, GN_STATE_PAUSED, now ? "paused (immediate)" : "paused");
        } else if ((size_t)c->step >= c->prog.nstep && strcmp(c->state, GN_STATE_RUNNING) == 0) {
            safe_state(c);
            gn_core_progress(c, 1);
            snprintf(c->current, sizeof c->current, "finished");
            gn_core_transition(c, GN_STATE_DONE, "all steps measured");
            gn_err fe; /* make "done" durable before anyone reads the database */
            gn_err_clear(&fe);
            pthread_mutex_unlock(&c->mu);
            gn_wq_flush(c->wq, &fe);
            pthread_mutex_lock(&c->mu);
        }
    }
    /* Leaving (SIGTERM): the instrument goes safe; an unfinished run stays running in the
     * database and comes back paused(recovered). */
    safe_state(c);
    pthread_mutex_unlock(&c->mu);
    return NULL;
}
