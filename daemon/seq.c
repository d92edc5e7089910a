/* seq.c — the sequencer thread: runs the current program step by step on the instrument,
 * pushing samples to the writer and a checkpoint after every completed step; obeys
 * pause (deferred: after the step; immediate: interrupt it), resume and abort (also of a
 * paused or suspended run); suspends on faults as the plan says (safe state, wait,
 * re-home, re-reference, dark, measure the interrupted step again) and ends done, failed
 * or aborted in the safe state, announcing the end only once it is committed.
 *
 * What each on_fault action does, by where the fault happened:
 *   after a completed step (lamp out of band, monitor drift, saturation):
 *     suspend: discard the step, safe state, wait, prepare, measure it again;
 *     fail: discard the step, safe state, failed;  flag: keep the step, note it, go on;
 *     skip: discard the step, note it, go on with the next one.
 *   inside a step (a device error, the lamp failing):
 *     suspend, fail: as above;
 *     flag: keep what the step measured, its samples marked GN_SAMPLE_INCOMPLETE, prepare
 *           again (the instrument's state is unknown) and go on with the next step;
 *     skip: discard the step, prepare again, go on with the next step.
 *   while preparing (re-home, warm-up, dark, reference after a resume or suspension):
 *     fail: failed; suspend, flag and skip all suspend — a preparation is not a program
 *     step that can be skipped or kept, and no step may pass unmeasured because of it.
 *     What the preparation had read goes (a partial dark or beam scan would spoil the
 *     normalisation), as does any interrupted step's or preparation's.
 * Suspensions in a row beyond max_retries fail the run. A writer stalled on a database
 * lock held by another connection suspends the run until it drains (no retry counted). */
#include "core_int.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* ---- heartbeat (read by the main loop for the watchdog) ---------------------------- */

static double wall_mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void gn_core_beat(gn_core *c)
{
    long long ms = (long long)(wall_mono() * 1e3);
    __atomic_store_n(&c->beat_ms, ms, __ATOMIC_RELAXED);
}

int gn_core_alive(gn_core *c, double max_age_s)
{
    if (__atomic_load_n(&c->seq_idle, __ATOMIC_RELAXED))
        return 1;
    long long ms = __atomic_load_n(&c->beat_ms, __ATOMIC_RELAXED);
    return wall_mono() * 1e3 - (double)ms <= max_age_s * 1e3;
}

static void set_idle(gn_core *c, int idle)
{
    __atomic_store_n(&c->seq_idle, idle, __ATOMIC_RELAXED);
    gn_core_beat(c);
}

/* ---- the sink: readings → writer messages --------------------------------------------- */

/* primary: the readings count as the step's samples; measured (primary or reference):
 * a saturated one trips the saturation suspender — a clipped beam scan would spoil the
 * incident power of every sample it normalises. */
static int push_readings(gn_core *c, int64_t stream, int primary, int measured,
                         const gn_reading *r, size_t n, gn_err *e)
{
    gn_core_beat(c);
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
            c->step_saturated += measured;
        }
        if (isfinite(r[k].monitor))
            c->last_monitor = r[k].monitor;
        if (primary && c->flag_next) {
            s->flags |= GN_SAMPLE_AFTER_RESUME;
            c->flag_next = 0;
        }
        int rc = gn_wq_push(c->wq, &m);
        if (rc == GN_EBUSY)
            return gn_err_set(e, GN_EBUSY,
                              "session database locked by another connection: the writer's "
                              "queue is full");
        if (rc)
            return gn_wq_failed(c->wq, e), GN_EDB;
        if (primary)
            c->step_samples++;
    }
    return 0;
}

static int sink_primary(void *ctx, int scan, const gn_reading *r, size_t n, gn_err *e)
{
    gn_core *c = ctx;
    return push_readings(c, c->stream_primary[scan], 1, 1, r, n, e);
}

static int sink_dark(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    gn_core *c = ctx;
    return push_readings(c, c->stream_dark, 0, 0, r, n, e);
}

static int sink_ref(void *ctx, const gn_reading *r, size_t n, gn_err *e)
{
    gn_core *c = ctx;
    for (size_t k = 0; k < n; k++)
        if (isfinite(r[k].monitor))
            c->ref_sum += r[k].monitor, c->ref_n++;
    return push_readings(c, c->stream_ref, 0, 1, r, n, e);
}

/* Polled by the executor and by every instrument wait: a quit, an immediate pause or an
 * abort interrupts the step. Also the sequencer's heartbeat while a step runs. */
int gn_core_seq_interrupted(void *ctx)
{
    gn_core *c = ctx;
    gn_core_beat(c);
    int req = __atomic_load_n(&c->req, __ATOMIC_RELAXED);
    return __atomic_load_n(&c->quit, __ATOMIC_RELAXED) || req == REQ_PAUSE_NOW || req == REQ_ABORT;
}

/* ---- helpers (lock held unless noted) ------------------------------------------------------ */

static void safe_state(gn_core *c)
{
    gn_err e;
    gn_err_clear(&e);
    if (gn_instr_safe(&c->ins, &e))
        gn_core_event(c, "safe_state_incomplete", NULL);
}

/* Paused: the axes stopped (and seen still), the shutter closed; the lamp stays warm so a
 * resume needs no new warm-up. */
static void pause_state(gn_core *c)
{
    gn_err e;
    gn_err_clear(&e);
    pthread_mutex_unlock(&c->mu);
    int rc = gn_instr_halt(&c->ins, &e);
    gn_err se;
    gn_err_clear(&se);
    int src = gn_shutter_open(&c->ins.shutter, 0, &se);
    pthread_mutex_lock(&c->mu);
    if (rc || src)
        gn_core_event(c, "safe_state_incomplete", NULL);
}

/* After an interrupted step: its samples go (committed or not), it runs again. */
static void discard_step(gn_core *c)
{
    gn_wq_msg m = {.kind = GN_WQ_DISCARD, .run = c->run};
    gn_wq_push(c->wq, &m);
    c->step_samples = 0; /* c->samples only counts completed steps */
}

static void checkpoint_next(gn_core *c)
{
    gn_wq_msg m = {.kind = GN_WQ_CHECKPOINT, .run = c->run, .step = c->step + 1};
    gn_wq_push(c->wq, &m);
    c->step++;
    c->retries = 0;
}

/* Which fault class an error belongs to, from its code and the failing device (never
 * the message text): a lamp that failed as seen from the beam path or the warm-up
 * (GN_ESOURCE), or any failure of the source device itself; everything else is a
 * device fault. */
static int fault_class(int rc, const gn_err *e)
{
    if (rc == GN_ESOURCE || strcmp(e->device, GN_INSTR_SOURCE) == 0)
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
    gn_exec_sink sink = {c, sink_primary, sink_dark, sink_ref, gn_core_seq_interrupted};
    gn_exec_describe(&c->plan, &c->prog, (size_t)k, c->current, sizeof c->current);
    pthread_mutex_unlock(&c->mu);
    int rc = gn_exec_step(&c->ins, &c->instr, &c->plan, &c->prog, (size_t)k, &sink, e);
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
    gn_exec_sink sink = {c, sink_primary, sink_dark, sink_ref, gn_core_seq_interrupted};
    snprintf(c->current, sizeof c->current, "re-home, warm-up, dark, reference");
    c->ref_sum = 0, c->ref_n = 0;
    pthread_mutex_unlock(&c->mu);
    int rc = 0;
    for (size_t k = 0; k < 4 && !rc; k++)
        rc = gn_exec_step(&c->ins, &c->instr, &c->plan, &mini, k, &sink, e);
    pthread_mutex_lock(&c->mu);
    if (!rc && c->ref_n > 0)
        c->ref_monitor = c->ref_sum / (double)c->ref_n;
    return rc;
}

static void wait_until_wall(gn_core *c, double unix_t)
{
    while (!c->quit && c->req == REQ_NONE && strcmp(c->state, GN_STATE_RUNNING) == 0) {
        gn_core_beat(c);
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
    if (gn_source_status_get(&c->ins.source, &st, &se) == 0 && (st.flags & GN_SOURCE_ON) &&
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

/* Wait up to `s` seconds of the run clock in short slices, so that a pause, abort or
 * SIGTERM is seen at once. Returns 0 when the wait ran out with the state still `state`. */
static int wait_in_state(gn_core *c, const char *state, double s)
{
    double until = gn_clock_now(c->clk) + s;
    while (!c->quit && c->req != REQ_ABORT && strcmp(c->state, state) == 0 &&
           gn_clock_now(c->clk) < until) {
        gn_core_beat(c);
        double t = fmin(until, gn_clock_now(c->clk) + 0.25);
        pthread_mutex_unlock(&c->mu);
        gn_clock_sleep_until(c->clk, t);
        pthread_mutex_lock(&c->mu);
    }
    return c->quit || c->req == REQ_ABORT || strcmp(c->state, state) != 0;
}

/* Suspend: safe state, wait, then prepare again and measure the step again (retry). */
static void suspend(gn_core *c, const gn_err *err)
{
    safe_state(c);
    if (c->retries >= c->cfg.max_retries) {
        gn_core_finish(c, GN_STATE_FAILED, err->msg);
        return;
    }
    c->retries++;
    gn_core_transition(c, GN_STATE_SUSPENDED, err->msg);
    if (wait_in_state(c, GN_STATE_SUSPENDED, c->cfg.suspend_retry_s))
        return; /* paused, aborted or stopping meanwhile */
    c->prepare = 1;
    gn_core_transition(c, GN_STATE_RUNNING, "retry after suspension");
}

enum { AT_AFTER_STEP, AT_IN_STEP, AT_PREPARE };

/* A fault of class fc (message err) where `at` says: what the plan says for that class
 * (the table at the top of this file). Lock held. */
static void on_fault(gn_core *c, int fc, int at, const gn_err *err)
{
    static const char *const kinds[GN_FC_N] = {"lamp_fault", "monitor_drift", "saturation",
                                               "device_fault"};
    static const char *const act_names[] = {"suspend", "fail", "flag", "skip"};
    int act = c->plan.on_fault[fc];
    char detail[480];
    json_t *d = json_pack("{s:s,s:s,s:s,s:I}", "error", err->msg, "action", act_names[act], "at",
                          at == AT_PREPARE ? "prepare" : at == AT_IN_STEP ? "step" : "after step",
                          "step", (json_int_t)c->step);
    char *dt = json_dumps(d, JSON_COMPACT);
    snprintf(detail, sizeof detail, "%s", dt ? dt : "{}");
    free(dt);
    json_decref(d);
    gn_core_event(c, kinds[fc], detail);
    if (at == AT_PREPARE) {
        discard_step(c); /* a partial dark or beam scan would spoil the normalisation */
        if (act == GN_ACT_FAIL) {
            safe_state(c);
            gn_core_finish(c, GN_STATE_FAILED, err->msg);
        } else {
            suspend(c, err);
        }
        return;
    }
    if (act == GN_ACT_FLAG && at == AT_IN_STEP) { /* keep the partial step, marked */
        gn_wq_msg m = {.kind = GN_WQ_MARK, .run = c->run};
        m.s.flags = GN_SAMPLE_INCOMPLETE;
        gn_wq_push(c->wq, &m);
        c->samples += c->step_samples;
        c->step_samples = 0;
        checkpoint_next(c);
        c->prepare = 1;
        gn_core_event(c, "step_incomplete", detail);
        return;
    }
    discard_step(c);
    if (act == GN_ACT_SKIP) {
        checkpoint_next(c);
        c->skipped++;
        if (at == AT_IN_STEP)
            c->prepare = 1;
        gn_core_event(c, "step_skipped", detail);
        return;
    }
    if (act == GN_ACT_FAIL) {
        safe_state(c);
        gn_core_finish(c, GN_STATE_FAILED, err->msg);
        return;
    }
    suspend(c, err);
}

/* The writer is stalled on a lock another connection holds and its queue is full: the
 * step goes, the instrument waits safe until the queue has drained to half, then the run
 * prepares and measures the step again. Not a retry of the plan's: nothing failed. */
static void storage_stall(gn_core *c, const gn_err *err)
{
    discard_step(c);
    safe_state(c);
    gn_core_transition(c, GN_STATE_SUSPENDED, err->msg);
    for (;;) {
        gn_wq_info wi;
        gn_wq_backlog(c->wq, &wi);
        if (gn_wq_failed(c->wq, NULL) || (!wi.stalled && wi.queued <= wi.capacity / 2))
            break;
        snprintf(c->current, sizeof c->current, "waiting for the database (%zu queued)",
                 wi.queued);
        gn_core_beat(c);
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_nsec += 100 * 1000000L;
        if (ts.tv_nsec >= 1000000000L)
            ts.tv_sec++, ts.tv_nsec -= 1000000000L;
        pthread_cond_timedwait(&c->cv, &c->mu, &ts);
        if (c->quit || c->req == REQ_ABORT || strcmp(c->state, GN_STATE_SUSPENDED) != 0)
            return;
    }
    c->prepare = 1;
    gn_core_transition(c, GN_STATE_RUNNING, "database writable again");
}

/* A step (or the preparation) ended with rc != 0. */
static void step_failed(gn_core *c, int rc, int at, gn_err *e)
{
    if (rc == GN_ECANCELED) { /* the step, or a preparation cut short: measured again */
        discard_step(c);
        return;
    }
    if (gn_wq_failed(c->wq, e)) {
        safe_state(c);
        gn_core_finish(c, GN_STATE_FAILED, e->msg);
    } else if (rc == GN_EBUSY) {
        storage_stall(c, e);
    } else {
        on_fault(c, fault_class(rc, e), at, e);
    }
}

/* One round of the running program: the preparation if due, then one step. */
static void run_round(gn_core *c)
{
    gn_err e;
    gn_err_clear(&e);
    if (c->prepare && (size_t)c->step >= c->prog.nstep)
        c->prepare = 0; /* nothing left to measure: no preparation needed */
    if (c->prepare) {
        c->step_samples = 0;
        int rc = prepare(c, &e);
        if (rc) {
            step_failed(c, rc, AT_PREPARE, &e);
            return;
        }
        c->prepare = 0;
        c->flag_next = 1;
        gn_core_event(c, "prepared", NULL);
    }
    if ((size_t)c->step >= c->prog.nstep)
        return;
    c->step_samples = 0;
    c->step_saturated = 0;
    int is_ref = c->prog.step[c->step].kind == GN_STEP_REFERENCE;
    if (is_ref)
        c->ref_sum = 0, c->ref_n = 0;
    int rc = run_step(c, c->step, &e);
    if (rc) {
        step_failed(c, rc, AT_IN_STEP, &e);
        return;
    }
    if (is_ref && c->ref_n > 0)
        c->ref_monitor = c->ref_sum / (double)c->ref_n;
    int fc = suspender(c, &e);
    if (fc >= 0 && c->plan.on_fault[fc] == GN_ACT_FLAG) { /* noted, step kept */
        char detail[400];
        json_str(detail, sizeof detail, "error", e.msg);
        gn_core_event(c, fc == GN_FC_LAMP ? "lamp_out_of_band" : "monitor_drift", detail);
        gn_err_clear(&e);
        fc = -1;
    }
    if (fc >= 0) {
        on_fault(c, fc, AT_AFTER_STEP, &e);
        return;
    }
    if (c->last_monitor > 0) { /* the monitor's time series, one per step */
        gn_wq_msg mm = {.kind = GN_WQ_SAMPLE};
        gn_sample_init(&mm.s);
        mm.s.stream = c->stream_mon;
        mm.s.t = gn_clock_now(c->clk);
        mm.s.v[0] = c->last_monitor;
        mm.s.monitor = c->last_monitor;
        if (gn_wq_push(c->wq, &mm) == GN_EBUSY) { /* the step is kept; this value waits */
        }
    }
    c->samples += c->step_samples;
    c->step_samples = 0;
    checkpoint_next(c);
    gn_core_progress(c, 0);
}

/* The program has run to its end: safe state, everything committed, then "done". */
static void finish_done(gn_core *c)
{
    safe_state(c);
    snprintf(c->current, sizeof c->current, "finished");
    char reason[96];
    if (c->skipped)
        snprintf(reason, sizeof reason, "all steps run, %ld skipped", c->skipped);
    else
        snprintf(reason, sizeof reason, "%s", GN_CORE_WHY_DONE);
    gn_core_finish(c, GN_STATE_DONE, reason);
    gn_core_progress(c, 1);
}

/* Pause and abort requests, between steps (and for paused or suspended runs). */
static void handle_requests(gn_core *c)
{
    if (c->req == REQ_ABORT) {
        __atomic_store_n(&c->req, REQ_NONE, __ATOMIC_RELAXED);
        safe_state(c);
        gn_core_finish(c, GN_STATE_ABORTED, GN_CORE_WHY_ABORTED);
    } else if ((c->req == REQ_PAUSE || c->req == REQ_PAUSE_NOW) &&
               strcmp(c->state, GN_STATE_RUNNING) == 0) {
        int now = c->req == REQ_PAUSE_NOW;
        __atomic_store_n(&c->req, REQ_NONE, __ATOMIC_RELAXED);
        pause_state(c);
        gn_core_transition(c, GN_STATE_PAUSED, now ? GN_CORE_WHY_PAUSED_NOW : GN_CORE_WHY_PAUSED);
    }
}

/* ---- the thread ------------------------------------------------------------------------------ */

void *gn_core_seq_main(void *arg)
{
    gn_core *c = arg;
    pthread_mutex_lock(&c->mu);
    while (!c->quit) {
        if (c->have_run && c->req == REQ_ABORT &&
            (!strcmp(c->state, GN_STATE_PAUSED) || !strcmp(c->state, GN_STATE_SUSPENDED) ||
             !strcmp(c->state, GN_STATE_IDLE))) {
            handle_requests(c);
            continue;
        }
        if (!c->have_run || strcmp(c->state, GN_STATE_RUNNING) != 0) {
            set_idle(c, 1);
            pthread_cond_wait(&c->cv, &c->mu);
            set_idle(c, 0);
            continue;
        }
        gn_core_beat(c);
        if (!isnan(c->start_at)) {
            wait_until_wall(c, c->start_at);
            if (c->quit || c->req != REQ_NONE || strcmp(c->state, GN_STATE_RUNNING) != 0) {
                if (!c->quit)
                    handle_requests(c);
                continue;
            }
            c->start_at = NAN;
            c->t_resume = gn_clock_now(c->clk);
        }
        run_round(c);
        if (c->quit)
            break;
        if (c->req != REQ_NONE) {
            handle_requests(c);
        } else if ((size_t)c->step >= c->prog.nstep && !c->prepare &&
                   strcmp(c->state, GN_STATE_RUNNING) == 0) {
            finish_done(c);
        }
    }
    /* Leaving (SIGTERM): the instrument goes safe; an unfinished run stays running in the
     * database and comes back paused(recovered). */
    safe_state(c);
    pthread_mutex_unlock(&c->mu);
    return NULL;
}
