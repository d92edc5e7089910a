/* core.c — goniod's core as the control server sees it: submit, pause, resume, abort,
 * status and run listings; the event queue for watchers; state transitions (each one an
 * event row and a protocol event); and start-up recovery, which puts an interrupted run
 * into paused(recovered) after discarding the samples of its unfinished step. */
#define GN_LOG_PREFIX "core"
#include "core_int.h"

#include <errno.h>
#include <fcntl.h>
#include <sys/file.h>
#include <math.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* ---- events ------------------------------------------------------------------------ */

void gn_core_emit(gn_core *c, json_t *ev)
{
    if (c->ev_count == GN_CORE_EVQ) { /* nobody drains: drop the oldest */
        json_decref(c->evq[c->ev_head]);
        c->ev_head = (c->ev_head + 1) % GN_CORE_EVQ;
        c->ev_count--;
    }
    c->evq[(c->ev_head + c->ev_count) % GN_CORE_EVQ] = ev;
    c->ev_count++;
    char b = 1;
    if (write(c->evpipe[1], &b, 1) < 0) { /* pipe full: the server is draining anyway */
    }
}

int gn_core_event_fd(gn_core *c)
{
    return c->evpipe[0];
}

int gn_core_next_event(gn_core *c, json_t **ev)
{
    char buf[256];
    while (read(c->evpipe[0], buf, sizeof buf) > 0) {
    }
    pthread_mutex_lock(&c->mu);
    int got = c->ev_count > 0;
    if (got) {
        *ev = c->evq[c->ev_head];
        c->ev_head = (c->ev_head + 1) % GN_CORE_EVQ;
        c->ev_count--;
    }
    pthread_mutex_unlock(&c->mu);
    return got;
}

void gn_core_event(gn_core *c, const char *kind, const char *detail_json)
{
    gn_wq_msg m = {.kind = GN_WQ_EVENT, .run = c->run, .t = gn_clock_now(c->clk)};
    snprintf(m.ev_kind, sizeof m.ev_kind, "%s", kind);
    m.detail = detail_json ? strdup(detail_json) : NULL;
    gn_wq_push(c->wq, &m);
    json_t *ev = json_pack("{s:s,s:I,s:s}", "class", "EVENT", "run", (json_int_t)c->run, "kind",
                           kind);
    if (detail_json) {
        json_t *d = json_loads(detail_json, 0, NULL);
        if (d)
            json_object_set_new(ev, "detail", d);
    }
    gn_core_emit(c, ev);
    snprintf(c->last_event, sizeof c->last_event, "%s%s%s", kind, detail_json ? " " : "",
             detail_json ? detail_json : "");
}

/* Queue the state row and its event row for a transition from -> to. */
static void record_transition(gn_core *c, const char *from, const char *to, const char *reason)
{
    gn_wq_msg st = {.kind = GN_WQ_STATE, .run = c->run};
    snprintf(st.to, sizeof st.to, "%s", to);
    gn_wq_push(c->wq, &st);
    gn_wq_msg m = {.kind = GN_WQ_EVENT, .run = c->run, .t = gn_clock_now(c->clk)};
    snprintf(m.ev_kind, sizeof m.ev_kind, "state");
    snprintf(m.from, sizeof m.from, "%s", from);
    snprintf(m.to, sizeof m.to, "%s", to);
    json_t *d = json_pack("{s:s,s:I}", "reason", reason ? reason : "", "step", (json_int_t)c->step);
    m.detail = json_dumps(d, JSON_COMPACT);
    json_decref(d);
    gn_wq_push(c->wq, &m);
}

/* The new state in memory, to watchers (STATE) and in the last-event line. */
static void announce_transition(gn_core *c, const char *from, const char *to, const char *reason)
{
    snprintf(c->state, sizeof c->state, "%s", to);
    snprintf(c->reason, sizeof c->reason, "%s", reason ? reason : "");
    if (!c->have_run)
        return;
    json_t *ev = json_pack("{s:s,s:I,s:s,s:s}", "class", "STATE", "run", (json_int_t)c->run,
                           "from", from, "to", to);
    if (reason && *reason)
        json_object_set_new(ev, "reason", json_string(reason));
    gn_core_emit(c, ev);
    snprintf(c->last_event, sizeof c->last_event, "%s -> %s%s%s", from, to,
             reason && *reason ? ": " : "", reason ? reason : "");
    pthread_cond_broadcast(&c->cv);
}

void gn_core_transition(gn_core *c, const char *to, const char *reason)
{
    char from[16];
    snprintf(from, sizeof from, "%s", c->state);
    if (c->have_run)
        record_transition(c, from, to, reason);
    announce_transition(c, from, to, reason);
}

static int finish_run(gn_store *s, void *arg, gn_err *e)
{
    return gn_store_run_finish(s, *(const long long *)arg, e);
}

void gn_core_finish(gn_core *c, const char *to, const char *reason)
{
    char from[16], why[128];
    snprintf(from, sizeof from, "%s", c->state);
    snprintf(why, sizeof why, "%s", reason ? reason : "");
    /* The run's device exchanges end here (its safe state came first); what the idle
     * daemon does later is no part of its transcript. */
    __atomic_store_n(&c->xrun, 0, __ATOMIC_RELAXED);
    if (c->have_run) {
        record_transition(c, from, to, why);
        gn_err fe;
        gn_err_clear(&fe);
        long long run = c->run;
        /* Waiting on the writer (the index of a two-day run takes tens of seconds) is not
         * a wedged sequencer: the watchdog keeps being fed meanwhile. */
        __atomic_store_n(&c->seq_idle, 1, __ATOMIC_RELAXED);
        pthread_mutex_unlock(&c->mu);
        /* The per-stream read index and counts, for listings and the post stages. */
        gn_err ie;
        gn_err_clear(&ie);
        if (gn_wq_call(c->wq, finish_run, &run, &ie))
            GN_LOG_WARN("run %lld: %s", run, ie.msg);
        int rc = gn_wq_flush(c->wq, &fe);
        pthread_mutex_lock(&c->mu);
        gn_core_beat(c);
        __atomic_store_n(&c->seq_idle, 0, __ATOMIC_RELAXED);
        if (rc && strcmp(to, GN_STATE_FAILED) != 0) {
            /* Not durable: the run did not end as recorded. Say so, as a failure. */
            snprintf(why, sizeof why, "database: %.100s", fe.msg);
            announce_transition(c, from, GN_STATE_FAILED, why);
            return;
        }
    }
    announce_transition(c, from, to, why);
}

static double eta(gn_core *c)
{
    if (!c->have_run || c->prog.nstep == 0)
        return NAN;
    double est_now = (size_t)c->step < c->prog.nstep ? c->prog.step[c->step].t_start : c->prog.duration;
    double remaining = c->prog.duration - est_now;
    double done = est_now - c->est_resume, took = gn_clock_now(c->clk) - c->t_resume;
    /* Measured pace once a little has been done; the model's estimate before that. */
    double pace = done > 60 && took > 0 ? took / done : 1.0;
    return remaining * pace;
}

void gn_core_progress(gn_core *c, int force)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    double w = (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
    if (!force && w - c->last_progress_wall < 0.25)
        return;
    c->last_progress_wall = w;
    json_t *ev = json_pack("{s:s,s:I,s:I,s:I,s:I}", "class", "PROGRESS", "run",
                           (json_int_t)c->run, "step", (json_int_t)c->step, "steps",
                           (json_int_t)c->prog.nstep, "samples", (json_int_t)c->samples);
    double t = eta(c);
    if (isfinite(t))
        json_object_set_new(ev, "eta_s", json_real(t));
    gn_core_emit(c, ev);
}

/* ---- status and listings --------------------------------------------------------------- */

void gn_core_status_get(gn_core *c, gn_core_status *st)
{
    pthread_mutex_lock(&c->mu);
    memset(st, 0, sizeof *st);
    snprintf(st->state, sizeof st->state, "%s", c->state);
    snprintf(st->reason, sizeof st->reason, "%s", c->reason);
    st->run = c->have_run ? c->run : 0;
    st->step = c->step;
    st->steps = (long)c->prog.nstep;
    st->samples = c->samples;
    double est = c->have_run && (size_t)c->step < c->prog.nstep ? c->prog.step[c->step].t_start
                                                                 : c->prog.duration;
    st->progress = c->have_run && c->prog.duration > 0 ? est / c->prog.duration : 0;
    if (!c->have_run || strcmp(c->state, GN_STATE_DONE) == 0)
        st->progress = c->have_run ? 1 : 0;
    st->eta_s = strcmp(c->state, GN_STATE_RUNNING) == 0 ? eta(c) : NAN;
    snprintf(st->current, sizeof st->current, "%s", c->current);
    snprintf(st->last_event, sizeof st->last_event, "%s", c->last_event);
    st->clock = gn_clock_now(c->clk);
    st->start_at = c->start_at;
    pthread_mutex_unlock(&c->mu);
}

void gn_core_status_line(gn_core *c, char *buf, size_t n)
{
    gn_core_status st;
    gn_core_status_get(c, &st);
    if (st.run)
        snprintf(buf, n, "run %lld: step %ld/%ld %s%s%s", st.run, st.step, st.steps, st.state,
                 st.reason[0] ? ": " : "", st.reason);
    else
        snprintf(buf, n, "idle");
}

/* One run of the listing; stored text is made valid UTF-8 (an imported sample name may
 * hold any bytes), so no run is left out. */
static int run_row(void *ctx, const gn_run_info *ri)
{
    char *name = gn_text_clean(ri->sample_name, GN_TEXT_JSON);
    char *uuid = gn_text_clean(ri->uuid, GN_TEXT_JSON);
    json_t *row = name && uuid ? json_pack("{s:I,s:s,s:s,s:s,s:s,s:s,s:I,s:I}", "id",
                                           (json_int_t)ri->id, "uuid", uuid, "created",
                                           ri->created, "origin", ri->origin, "state", ri->state,
                                           "sample_name", name, "streams",
                                           (json_int_t)ri->streams, "samples",
                                           (json_int_t)ri->samples)
                               : NULL;
    free(name);
    free(uuid);
    if (!row)
        return GN_ENOMEM;
    json_array_append_new(ctx, row);
    return 0;
}

int gn_core_runs_json(gn_core *c, json_t **runs, gn_err *e)
{
    if (!c->reader && gn_store_open(&c->reader, c->db_path, GN_STORE_RDONLY, e))
        return e->code;
    *runs = json_array();
    int rc = gn_store_runs(c->reader, run_row, *runs, e);
    if (rc == GN_ENOMEM)
        gn_err_set(e, rc, "%s: runs: out of memory", c->db_path);
    if (rc) {
        json_decref(*runs);
        *runs = NULL;
    }
    return rc;
}

/* ---- control -------------------------------------------------------------------------- */

static int active(const gn_core *c)
{
    return c->have_run && (strcmp(c->state, GN_STATE_RUNNING) == 0 ||
                           strcmp(c->state, GN_STATE_PAUSED) == 0 ||
                           strcmp(c->state, GN_STATE_SUSPENDED) == 0 ||
                           strcmp(c->state, GN_STATE_IDLE) == 0);
}

typedef struct create_ctx {
    gn_core *c;
    const gn_plan *p;
    const gn_program *g;
    long long run;
    int64_t *streams; /* nscan primaries, then dark, reference, monitor */
} create_ctx;

/* On the writer's connection: the run, its state row and every stream it will fill. */
static int create_run(gn_store *s, void *arg, gn_err *e)
{
    create_ctx *cc = arg;
    /* What a normaliser needs to know of the instrument besides the samples: the
     * detector's aperture (a measurement fact, for the resolution flag and a later
     * deconvolution), its shot-noise figure and gain ranges, and how references are
     * taken. Nothing the simulator alone knows. */
    const gn_sim_config *ic = &cc->c->sim;
    json_t *meta = json_pack("{s:s,s:I,s:I,s:f,s:{s:f,s:f,s:i,s:s}}", "hash", cc->g->hash,
                             "steps", (json_int_t)cc->g->nstep, "scans",
                             (json_int_t)cc->g->nscan, "estimated_s", cc->g->duration,
                             "instrument", "aperture_sr", ic->model.det.aperture_sr, "shot",
                             ic->det.shot, "gains", ic->model.det.ngains, "reference", "beam_scan");
    /* The simulated backend records its sample, the truth a simulated run is judged by
     * (a normaliser never reads it: only what a real instrument records). */
    json_object_set_new(meta, "clock",
                        json_pack("{s:s,s:f,s:f}", "kind",
                                  gn_clock_is_virtual(cc->c->clk) ? "virtual" : "wall", "speed",
                                  cc->c->cfg.clock_speed, "track_lead", cc->c->cfg.track_lead));
    if (cc->c->world) {
        char desc[256];
        if (cc->c->cfg.sample_fn)
            snprintf(desc, sizeof desc, "replayed run (an interpolant of its samples)");
        else
            gn_sim_sample_describe(cc->c->sample, desc, sizeof desc);
        json_object_set_new(meta, "simulator", json_pack("{s:s}", "sample", desc));
    }
    char *mt = json_dumps(meta, JSON_COMPACT);
    json_decref(meta);
    gn_run_new rn = {.origin = "goniod",
                     .sample_name = cc->p->sample_name,
                     .sample_label = cc->p->sample_label[0] ? cc->p->sample_label : NULL,
                     .plan_json = cc->p->json,
                     .meta_json = mt,
                     .state = GN_STATE_RUNNING};
    int64_t id = 0;
    int rc = gn_store_run_create(s, &rn, &id, e);
    free(mt);
    cc->run = id;
    for (size_t k = 0; k < cc->g->nscan && !rc; k++) {
        const gn_prog_scan *ps = &cc->g->scan[k];
        gn_stream_new sn = {.run = id, .kind = "primary",
                            .theta_i = cc->p->incident[ps->incident][0],
                            .phi_i = cc->p->incident[ps->incident][1],
                            .hemisphere = ps->hemisphere, .quantity = "raw", .unit = "[uA]",
                            .channels = 1, .normalised = 0, .source = "goniod"};
        rc = gn_store_stream_create(s, &sn, &cc->streams[k], e);
    }
    const char *kinds[3] = {"dark", "reference", "monitor"};
    for (int k = 0; k < 3 && !rc; k++) {
        gn_stream_new sn = {.run = id, .kind = kinds[k], .quantity = "raw", .unit = "[uA]",
                            .channels = 1, .source = "goniod"};
        rc = gn_store_stream_create(s, &sn, &cc->streams[cc->g->nscan + k], e);
    }
    return rc;
}

/* Lock held: forget the current run's program. */
static void drop_run(gn_core *c)
{
    if (!c->have_run)
        return;
    gn_program_free(&c->prog);
    gn_plan_free(&c->plan);
    free(c->stream_primary);
    c->stream_primary = NULL;
    c->have_run = 0;
    __atomic_store_n(&c->xrun, 0, __ATOMIC_RELAXED);
}

/* Make run the current one: its plan, program and streams (nscan primaries, then dark,
 * reference and monitor) now belong to the core. */
static void adopt_run(gn_core *c, gn_plan *p, gn_program *g, int64_t *streams, long long run)
{
    c->plan = *p;
    c->prog = *g;
    c->stream_primary = streams;
    c->stream_dark = streams[g->nscan];
    c->stream_ref = streams[g->nscan + 1];
    c->stream_mon = streams[g->nscan + 2];
    c->run = run;
    c->have_run = 1;
    __atomic_store_n(&c->xrun, run, __ATOMIC_RELAXED);
}

/* Refusal before any work: a run is active, or another submission is compiling. */
static int busy_refusal(gn_core *c, gn_err *e)
{
    if (active(c))
        return gn_err_set(e, GN_ESTATE, GN_CORE_MSG_BUSY, c->run, c->state);
    if (c->compiling)
        return gn_err_set(e, GN_ESTATE, "another plan is being compiled: one run at a time");
    return 0;
}

/* Parse, compile, create the run and make it current. Runs on any thread but the
 * sequencer's; the lock is taken only to check and to adopt. */
static int submit_work(gn_core *c, const char *text, size_t len, double start_at,
                       long long *run, gn_err *e)
{
    gn_plan p;
    gn_program g;
    int rc = gn_plan_parse(&p, text, len, "plan", e);
    if (rc)
        return rc;
    if (isnan(start_at))
        start_at = p.start_at;
    if ((rc = gn_plan_compile(&p, &c->instr, &g, e))) {
        gn_plan_free(&p);
        return rc;
    }
    for (size_t k = 0; k < g.nproblem; k++)
        if (g.problem[k].fatal) {
            gn_err_set(e, GN_EINVAL, GN_CORE_MSG_PLAN, g.problem[k].path, g.problem[k].what);
            gn_program_free(&g);
            gn_plan_free(&p);
            return GN_EINVAL;
        }
    pthread_mutex_lock(&c->mu);
    if (active(c)) { /* a synchronous submission may have come first */
        rc = gn_err_set(e, GN_ESTATE, GN_CORE_MSG_BUSY, c->run, c->state);
        pthread_mutex_unlock(&c->mu);
        gn_program_free(&g);
        gn_plan_free(&p);
        return rc;
    }
    pthread_mutex_unlock(&c->mu);
    int64_t *streams = calloc(g.nscan + GN_CORE_EXTRA_STREAMS, sizeof *streams);
    create_ctx cc = {c, &p, &g, 0, streams};
    if (!streams)
        rc = gn_err_set(e, GN_ENOMEM, "out of memory");
    else
        rc = gn_wq_call(c->wq, create_run, &cc, e);
    if (rc) {
        free(streams);
        gn_program_free(&g);
        gn_plan_free(&p);
        return rc;
    }
    pthread_mutex_lock(&c->mu);
    drop_run(c);
    adopt_run(c, &p, &g, streams, cc.run);
    c->step = 0;
    c->samples = c->step_samples = 0;
    __atomic_store_n(&c->req, REQ_NONE, __ATOMIC_RELAXED);
    c->prepare = 0;
    c->flag_next = 0;
    c->retries = 0;
    c->start_at = start_at;
    c->t_resume = gn_clock_now(c->clk);
    c->est_resume = 0;
    snprintf(c->state, sizeof c->state, "%s", GN_STATE_IDLE);
    char detail[160];
    snprintf(detail, sizeof detail, "{\"hash\":\"%s\",\"steps\":%zu,\"estimated_s\":%.0f}", g.hash,
             g.nstep, g.duration);
    gn_core_event(c, "submitted", detail);
    gn_core_transition(c, GN_STATE_RUNNING,
                       isnan(start_at) ? GN_CORE_WHY_SUBMITTED : GN_CORE_WHY_WAITING);
    *run = c->run;
    pthread_cond_broadcast(&c->cv);
    pthread_mutex_unlock(&c->mu);
    return 0;
}

int gn_core_submit(gn_core *c, const char *text, size_t len, double start_at, long long *run,
                   gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int rc = busy_refusal(c, e);
    pthread_mutex_unlock(&c->mu);
    return rc ? rc : submit_work(c, text, len, start_at, run, e);
}

static void *submit_thread(void *arg)
{
    gn_core *c = arg;
    gn_err e;
    gn_err_clear(&e);
    long long run = 0;
    int rc = submit_work(c, c->sub_text, c->sub_len, c->sub_start_at, &run, &e);
    pthread_mutex_lock(&c->mu);
    free(c->sub_text);
    c->sub_text = NULL;
    c->sub_rc = rc;
    c->sub_run = run;
    c->sub_err = e;
    c->sub_done = 1;
    c->compiling = 0;
    char b = 1;
    if (write(c->evpipe[1], &b, 1) < 0) { /* full: the server is awake anyway */
    }
    pthread_mutex_unlock(&c->mu);
    return NULL;
}

/* Lock held: wait for a finished worker thread. */
static void join_submit(gn_core *c)
{
    if (!c->sub_joinable)
        return;
    c->sub_joinable = 0;
    pthread_t th = c->sub_th;
    pthread_mutex_unlock(&c->mu);
    pthread_join(th, NULL);
    pthread_mutex_lock(&c->mu);
}

int gn_core_submit_start(gn_core *c, const char *text, size_t len, double start_at, gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int rc = busy_refusal(c, e);
    if (!rc && c->sub_done)
        rc = gn_err_set(e, GN_ESTATE, "the last submission's outcome was not collected");
    if (!rc && !(c->sub_text = malloc(len + 1)))
        rc = gn_err_set(e, GN_ENOMEM, "out of memory for the plan");
    if (!rc) {
        c->compiling = 1; /* before the join lets go of the lock */
        join_submit(c);   /* the previous worker, long finished */
        memcpy(c->sub_text, text, len);
        c->sub_text[len] = 0;
        c->sub_len = len;
        c->sub_start_at = start_at;
        if (pthread_create(&c->sub_th, NULL, submit_thread, c)) {
            c->compiling = 0;
            free(c->sub_text);
            c->sub_text = NULL;
            rc = gn_err_set(e, GN_ENOMEM, "cannot start the compiler thread");
        } else {
            c->sub_joinable = 1;
        }
    }
    pthread_mutex_unlock(&c->mu);
    return rc;
}

int gn_core_submit_poll(gn_core *c, int *rc, long long *run, gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int got = c->sub_done;
    if (got) {
        c->sub_done = 0;
        *rc = c->sub_rc;
        *run = c->sub_run;
        if (c->sub_rc)
            gn_err_set(e, c->sub_rc, "%s", c->sub_err.msg);
        join_submit(c);
    }
    pthread_mutex_unlock(&c->mu);
    return got;
}

int gn_core_pause(gn_core *c, int immediate, gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int rc = 0;
    if (!c->have_run || (strcmp(c->state, GN_STATE_RUNNING) && strcmp(c->state, GN_STATE_SUSPENDED)))
        rc = gn_err_set(e, GN_ESTATE, GN_CORE_MSG_NO_PAUSE, c->state);
    else if (strcmp(c->state, GN_STATE_SUSPENDED) == 0)
        gn_core_transition(c, GN_STATE_PAUSED, "paused while suspended");
    else
        __atomic_store_n(&c->req, immediate ? REQ_PAUSE_NOW : REQ_PAUSE, __ATOMIC_RELAXED);
    pthread_cond_broadcast(&c->cv);
    pthread_mutex_unlock(&c->mu);
    return rc;
}

int gn_core_resume(gn_core *c, gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int rc = 0;
    if (!c->have_run || strcmp(c->state, GN_STATE_PAUSED) != 0) {
        rc = gn_err_set(e, GN_ESTATE, GN_CORE_MSG_NO_RESUME, c->state);
    } else {
        __atomic_store_n(&c->req, REQ_NONE, __ATOMIC_RELAXED);
        c->prepare = 1; /* re-home, re-reference, dark; flag the first point */
        c->retries = 0;
        c->t_resume = gn_clock_now(c->clk);
        c->est_resume = (size_t)c->step < c->prog.nstep ? c->prog.step[c->step].t_start : 0;
        gn_core_transition(c, GN_STATE_RUNNING, GN_CORE_WHY_RESUMED);
    }
    pthread_mutex_unlock(&c->mu);
    return rc;
}

int gn_core_abort(gn_core *c, gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int rc = 0;
    if (!active(c))
        rc = gn_err_set(e, GN_ESTATE, GN_CORE_MSG_NO_ABORT, c->state);
    else if (c->req == REQ_ABORT)
        rc = gn_err_set(e, GN_ESTATE, "run %lld: abort already requested", c->run);
    else /* the sequencer interrupts any step, goes safe and records the end */
        __atomic_store_n(&c->req, REQ_ABORT, __ATOMIC_RELAXED);
    pthread_cond_broadcast(&c->cv);
    pthread_mutex_unlock(&c->mu);
    return rc;
}

/* ---- recovery, open and close ------------------------------------------------------------ */

/* A goniod run that was not finished when the daemon stopped: load it as paused. */
static int recover(gn_core *c, gn_err *e)
{
    sqlite3 *db = gn_store_db(c->store);
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(db,
                           "SELECT r.id, r.plan, r.meta, rs.state, rs.step, rs.last_seq FROM run r "
                           "JOIN run_state rs ON rs.run_id=r.id WHERE r.origin='goniod' AND "
                           "rs.state IN ('idle','running','paused','suspended') "
                           "ORDER BY r.id DESC LIMIT 1",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_err_set(e, GN_EDB, "%s: recovery: %s", c->db_path, sqlite3_errmsg(db));
    int rc = 0;
    if (sqlite3_step(st) != SQLITE_ROW) {
        sqlite3_finalize(st);
        return 0;
    }
    long long run = sqlite3_column_int64(st, 0);
    const char *plan = (const char *)sqlite3_column_text(st, 1);
    const char *meta = (const char *)sqlite3_column_text(st, 2);
    char was[16];
    snprintf(was, sizeof was, "%s", (const char *)sqlite3_column_text(st, 3));
    long step = (long)sqlite3_column_int64(st, 4);
    long long last_seq = sqlite3_column_int64(st, 5);
    gn_plan p;
    gn_program g;
    json_t *mj = meta ? json_loads(meta, 0, NULL) : NULL;
    const char *hash = json_string_value(json_object_get(mj, "hash"));
    gn_err pe; /* the parser's message goes after the run's name, not instead of it */
    gn_err_clear(&pe);
    if (!plan || gn_plan_parse(&p, plan, strlen(plan), "plan", &pe)) {
        rc = gn_err_set(e, GN_EDB, "%s: run %lld: stored plan unreadable%s%s", c->db_path, run,
                        plan ? ": " : "", pe.msg);
    } else if ((rc = gn_plan_compile(&p, &c->instr, &g, e))) {
        gn_plan_free(&p);
    } else if (!hash || strcmp(hash, g.hash) != 0) {
        rc = gn_err_set(e, GN_EDB, "%s: run %lld: plan hash %s does not match the stored %s",
                        c->db_path, run, g.hash, hash ? hash : "(none)");
        gn_program_free(&g);
        gn_plan_free(&p);
    }
    json_decref(mj);
    sqlite3_finalize(st);
    if (rc)
        return rc;
    /* Streams in creation order: the primaries by scan, then dark, reference, monitor. */
    int64_t *streams = calloc(g.nscan + GN_CORE_EXTRA_STREAMS, sizeof *streams);
    size_t n = 0;
    sqlite3_prepare_v2(db, "SELECT id FROM stream WHERE run_id=? ORDER BY id", -1, &st, NULL);
    sqlite3_bind_int64(st, 1, run);
    while (streams && sqlite3_step(st) == SQLITE_ROW && n < g.nscan + GN_CORE_EXTRA_STREAMS)
        streams[n++] = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    size_t want = g.nscan + GN_CORE_EXTRA_STREAMS; /* before g is freed */
    if (n != want) {
        free(streams);
        gn_program_free(&g);
        gn_plan_free(&p);
        return gn_err_set(e, GN_EDB, "%s: run %lld: %zu streams, expected %zu", c->db_path, run,
                          n, want);
    }
    /* Samples past the checkpoint belong to the step that did not finish: it is measured
     * again, so they go (in one transaction with the state change). */
    char sql[512];
    snprintf(sql, sizeof sql,
             "BEGIN IMMEDIATE; DELETE FROM sample WHERE stream_id IN (SELECT id FROM stream "
             "WHERE run_id=%lld) AND id > %lld; UPDATE run_state SET state='paused' WHERE "
             "run_id=%lld; COMMIT;",
             run, last_seq, run);
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK) {
        rc = gn_err_set(e, GN_EDB, "%s: recovery of run %lld: %s", c->db_path, run, msg);
        sqlite3_free(msg);
        sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
        free(streams);
        gn_program_free(&g);
        gn_plan_free(&p);
        return rc;
    }
    int discarded = sqlite3_changes(db);
    int64_t samples = 0; /* the store's per-stream counts: no scan of the sample table */
    if ((rc = gn_store_run_count(c->store, run, "primary", &samples, e))) {
        free(streams);
        gn_program_free(&g);
        gn_plan_free(&p);
        return rc;
    }
    adopt_run(c, &p, &g, streams, run);
    c->step = step;
    c->samples = samples;
    c->start_at = NAN;
    /* The run clock (virtual or wall) goes on from the last recorded time, so time stamps
     * stay unique and increasing across restarts. */
    snprintf(sql, sizeof sql,
             "SELECT max(t) FROM sample WHERE stream_id IN (SELECT id FROM stream WHERE "
             "run_id=%lld)",
             run);
    sqlite3_prepare_v2(db, sql, -1, &st, NULL);
    if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_type(st, 0) != SQLITE_NULL)
        c->clock_t0 = ceil(sqlite3_column_double(st, 0)) + 1;
    sqlite3_finalize(st);
    snprintf(c->state, sizeof c->state, "%s", GN_STATE_PAUSED);
    snprintf(c->reason, sizeof c->reason, "recovered");
    c->prepare = 1;
    c->est_resume = (size_t)step < g.nstep ? g.step[step].t_start : 0;
    (void)discarded;
    (void)was;
    return 0;
}

/* One goniod per session database: an exclusive flock on "<db>.lock", held for the
 * core's life (the kernel drops it when the process dies, so a crash leaves no stale
 * lock). The holder's pid is written into the file for the message. */
static int lock_db(gn_core *c, gn_err *e)
{
    char path[1100];
    snprintf(path, sizeof path, "%s.lock", c->db_path);
    int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0640);
    if (fd < 0)
        return gn_err_set(e, GN_EIO, "%s: cannot create the lock file: %s", path, strerror(errno));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        int err = errno;
        char pid[32] = "";
        ssize_t n = pread(fd, pid, sizeof pid - 1, 0);
        pid[n > 0 ? n : 0] = 0;
        pid[strcspn(pid, "\n")] = 0;
        close(fd);
        if (err == EWOULDBLOCK)
            return gn_err_set(e, GN_ESTATE,
                              "%s: another goniod%s%s%s is running on this session database "
                              "(one daemon per database)",
                              c->db_path, pid[0] ? " (pid " : "", pid, pid[0] ? ")" : "");
        return gn_err_set(e, GN_EIO, "%s: cannot lock: %s", path, strerror(err));
    }
    char pid[32];
    int n = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
    if (ftruncate(fd, 0) != 0 || pwrite(fd, pid, (size_t)n, 0) != n) {
        /* the lock holds; only the message would lack the pid */
    }
    c->lock_fd = fd;
    return 0;
}

/* Each device exchange while a run is current, into that run's transcript (through the
 * writer: never a database call on the instrument's thread). */
static void core_xrec(void *ctx, const gn_xrec *x)
{
    gn_core *c = ctx;
    long long run = __atomic_load_n(&c->xrun, __ATOMIC_RELAXED);
    if (run > 0 && c->wq)
        gn_wq_push_xrec(c->wq, run, x);
}

/* The devices goniod drives: cfg->devices, or every device simulated. A world (and the
 * simulated sample in it) exists only when some device is sim-*; replay-* devices take
 * the transcript being replayed as env; hardware drivers take none. A sim-* and a
 * replay-* device cannot share one instrument (their env differs). */
static int open_instrument(gn_core *c, const gn_core_cfg *cfg, gn_err *e)
{
    size_t n = cfg->devices ? cfg->ndevices : GN_INSTR_NDEVICES;
    c->devcfg = calloc(n ? n : 1, sizeof *c->devcfg);
    if (!c->devcfg)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    c->ndev = n;
    int nsim = 0, nreplay = 0;
    for (size_t k = 0; k < n; k++) {
        if (cfg->devices)
            c->devcfg[k] = cfg->devices[k];
        else
            c->devcfg[k] = (gn_dev_config){.name = gn_instr_devices[k].name,
                                           .driver = gn_instr_devices[k].sim_driver,
                                           .where = "built-in sim"};
        const char *d = c->devcfg[k].driver ? c->devcfg[k].driver : "";
        nsim += strncmp(d, "sim-", 4) == 0;
        nreplay += strncmp(d, "replay-", 7) == 0;
    }
    if (nsim && nreplay)
        return gn_err_set(e, GN_EINVAL, "instrument: sim-* and replay-* devices cannot be mixed");
    if (nreplay && !cfg->replay)
        return gn_err_set(e, GN_EINVAL, "instrument: replay-* devices need a transcript");
    gn_registry two;
    int rc;
    if ((rc = gn_registry_join(&two, c->regs, 48, gn_sim_registry(), gn_drivers_registry(), e)) ||
        (rc = gn_registry_join(&c->reg, c->regs + 48, 48, &two, gn_replay_registry(), e)))
        return rc;
    void *env = cfg->replay;
    if (nsim) {
        if ((rc = gn_sim_world_new(&c->world, &c->sim, c->clk, e)))
            return rc;
        if (cfg->sample_fn)
            gn_sim_world_set_sample_vec(c->world, cfg->sample_fn, cfg->sample_ctx);
        else
            gn_sim_world_set_sample_vec(c->world, gn_sim_sample_bsdf_vec, c->sample);
        env = c->world;
    }
    if ((rc = gn_instr_open(&c->ins, &c->reg, c->devcfg, n, c->clk, env, e)))
        return rc;
    c->ins_open = 1;
    if (cfg->record) {
        gn_dev *d[GN_NAXES + 4] = {&c->ins.axis[0], &c->ins.axis[1], &c->ins.axis[2],
                                   &c->ins.axis[3], &c->ins.source, &c->ins.shutter,
                                   &c->ins.detector, &c->ins.monitor};
        for (int k = 0; k < GN_NAXES + 4; k++)
            if (d[k]->drv && (rc = gn_record_wrap(d[k], c->clk, core_xrec, c, e)))
                return rc;
    }
    return 0;
}

int gn_core_open(gn_core **out, const gn_core_cfg *cfg, gn_err *e)
{
    *out = NULL;
    gn_core *c = calloc(1, sizeof *c);
    if (!c)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    c->cfg = *cfg;
    snprintf(c->db_path, sizeof c->db_path, "%s", cfg->db_path);
    c->start_at = NAN;
    snprintf(c->state, sizeof c->state, "%s", GN_STATE_IDLE);
    pthread_mutex_init(&c->mu, NULL);
    pthread_cond_init(&c->cv, NULL);
    c->evpipe[0] = c->evpipe[1] = -1;
    c->lock_fd = -1;
    int rc = 0;
    if ((rc = lock_db(c, e)))
        goto fail;
    if (pipe(c->evpipe) != 0) {
        rc = gn_err_set(e, GN_EIO, "cannot create event pipe");
        goto fail;
    }
    for (int k = 0; k < 2; k++)
        fcntl(c->evpipe[k], F_SETFL, O_NONBLOCK), fcntl(c->evpipe[k], F_SETFD, FD_CLOEXEC);
    c->sample = gn_sim_sample_new();
    gn_sim_config_default(&c->sim);
    if (!c->sample) {
        rc = gn_err_set(e, GN_ENOMEM, "out of memory");
        goto fail;
    }
    if ((cfg->sim_config &&
         (rc = gn_sim_config_load(&c->sim, cfg->sim_config, gn_sim_sample_kv, c->sample, e))) ||
        (rc = gn_sim_sample_ready(c->sample, e)))
        goto fail;
    c->instr = c->sim.model; /* recovery recompiles the interrupted run against it */
    if ((rc = gn_store_open(&c->store, cfg->db_path, GN_STORE_RW, e)) || (rc = recover(c, e)))
        goto fail;
    c->clk = cfg->clock_virtual ? gn_clock_paced_new(c->clock_t0, cfg->clock_speed)
             : cfg->clock_speed > 0 ? gn_clock_wall_scaled_new(c->clock_t0, cfg->clock_speed)
                                    : gn_clock_wall_at(c->clock_t0);
    if (!c->clk) {
        rc = gn_err_set(e, GN_ENOMEM, "out of memory");
        goto fail;
    }
    c->t_resume = gn_clock_now(c->clk);
    if ((rc = gn_wq_start(&c->wq, c->store, cfg->queue_cap ? cfg->queue_cap : 1 << 16,
                          cfg->commit_interval > 0 ? cfg->commit_interval : 0.5, e)) ||
        (rc = open_instrument(c, cfg, e)))
        goto fail;
    c->ins.track_lead = cfg->track_lead;
    c->ins.cancel = gn_core_seq_interrupted;
    c->ins.cancel_ctx = c;
    /* The instrument starts in its safe state, before anyone is told the daemon is up. */
    gn_err se;
    gn_err_clear(&se);
    if (gn_instr_safe(&c->ins, &se)) {
        rc = gn_err_set(e, GN_EIO, "safe state at start-up: %s", se.msg);
        goto fail;
    }
    if (c->have_run) {
        pthread_mutex_lock(&c->mu);
        gn_core_event(c, "recovered", NULL);
        snprintf(c->last_event, sizeof c->last_event, "recovered: run %lld paused at step %ld",
                 c->run, c->step);
        pthread_mutex_unlock(&c->mu);
    }
    gn_core_beat(c); /* alive from the start: the thread soon waits for work */
    if (pthread_create(&c->seq, NULL, gn_core_seq_main, c)) {
        rc = gn_err_set(e, GN_ENOMEM, "cannot start the sequencer thread");
        goto fail;
    }
    c->seq_started = 1;
    *out = c;
    return 0;
fail:
    gn_core_close(c);
    return rc;
}

void gn_core_close(gn_core *c)
{
    if (!c)
        return;
    pthread_mutex_lock(&c->mu);
    join_submit(c); /* a compile in flight finishes first: it uses the writer */
    pthread_mutex_unlock(&c->mu);
    /* A run interrupted by the shutdown keeps its transcript up to here: the closing safe
     * state is the daemon's, not the run's (a replay would not make it). */
    __atomic_store_n(&c->xrun, 0, __ATOMIC_RELAXED);
    if (c->seq_started) {
        pthread_mutex_lock(&c->mu);
        __atomic_store_n(&c->quit, 1, __ATOMIC_RELAXED); /* interrupts the current step (its samples are discarded) */
        pthread_cond_broadcast(&c->cv);
        pthread_mutex_unlock(&c->mu);
        pthread_join(c->seq, NULL);
    }
    if (c->ins_open) {
        gn_err ign;
        gn_err_clear(&ign);
        gn_instr_safe(&c->ins, &ign);
        gn_instr_close(&c->ins);
    }
    gn_sim_world_free(c->world);
    free(c->devcfg);
    gn_wq_stop(c->wq);
    gn_store_close(c->reader);
    gn_store_close(c->store);
    drop_run(c);
    for (size_t k = 0; k < c->ev_count; k++)
        json_decref(c->evq[(c->ev_head + k) % GN_CORE_EVQ]);
    for (int k = 0; k < 2; k++)
        if (c->evpipe[k] >= 0)
            close(c->evpipe[k]);
    gn_sim_sample_free(c->sample);
    gn_clock_free(c->clk);
    if (c->lock_fd >= 0)
        close(c->lock_fd); /* releases the flock */
    pthread_mutex_destroy(&c->mu);
    pthread_cond_destroy(&c->cv);
    free(c);
}
