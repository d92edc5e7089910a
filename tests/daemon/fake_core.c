/* fake_core.c — the scripted gn_core of fake_core.h: every gn_core_* function of
 * daemon.h with predictable behaviour, STATE events on each transition, and an event fd
 * that is a non-blocking pipe holding one byte while events are queued. */
#include "fake_core.h"
#include "core_msg.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define FAKE_MAX_RUNS 64

struct gn_core {
    pthread_mutex_t mu;
    int pipe[2];
    int signalled; /* a byte sits in the pipe */
    json_t *queue; /* array of queued events */
    long flood_left;
    long flood_seq;
    size_t flood_bytes;
    fake_info info;
    char reason[128];
    long long run, nruns;
    char run_state[FAKE_MAX_RUNS][16];
    long step, steps;
    long long samples;
    double eta_s, start_at;
    int runs_fail, runs_null;
    /* gn_core_submit_start: the outcome, ready at once (the fake compiles nothing) */
    int sub_done, sub_rc;
    long long sub_run;
    gn_err sub_err;
};

gn_core *fake_core_new(void)
{
    gn_core *c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    pthread_mutex_init(&c->mu, NULL);
    if (pipe(c->pipe) != 0) {
        free(c);
        return NULL;
    }
    for (int k = 0; k < 2; k++) {
        fcntl(c->pipe[k], F_SETFL, fcntl(c->pipe[k], F_GETFL) | O_NONBLOCK);
        fcntl(c->pipe[k], F_SETFD, FD_CLOEXEC);
    }
    c->queue = json_array();
    snprintf(c->info.state, sizeof c->info.state, "%s", GN_STATE_IDLE);
    c->info.last_start_at = NAN;
    c->eta_s = c->start_at = NAN;
    return c;
}

void fake_core_free(gn_core *c)
{
    if (!c)
        return;
    close(c->pipe[0]);
    close(c->pipe[1]);
    json_decref(c->queue);
    pthread_mutex_destroy(&c->mu);
    free(c);
}

/* Make the fd readable (lock held). */
static void signal_locked(gn_core *c)
{
    if (c->signalled)
        return;
    char b = 1;
    if (write(c->pipe[1], &b, 1) == 1)
        c->signalled = 1;
}

static void push_locked(gn_core *c, json_t *ev)
{
    json_array_append_new(c->queue, ev);
    signal_locked(c);
}

void fake_core_push(gn_core *c, json_t *ev)
{
    pthread_mutex_lock(&c->mu);
    push_locked(c, ev);
    pthread_mutex_unlock(&c->mu);
}

void fake_core_flood(gn_core *c, long n, size_t detail_bytes)
{
    pthread_mutex_lock(&c->mu);
    c->flood_left += n;
    c->flood_bytes = detail_bytes;
    signal_locked(c);
    pthread_mutex_unlock(&c->mu);
}

void fake_core_progress(gn_core *c, long step, long steps, long long samples, double eta_s)
{
    pthread_mutex_lock(&c->mu);
    c->step = step;
    c->steps = steps;
    c->samples = samples;
    c->eta_s = eta_s;
    pthread_mutex_unlock(&c->mu);
}

void fake_core_runs_mode(gn_core *c, int fail, int with_null)
{
    pthread_mutex_lock(&c->mu);
    c->runs_fail = fail;
    c->runs_null = with_null;
    pthread_mutex_unlock(&c->mu);
}

void fake_core_info(gn_core *c, fake_info *out)
{
    pthread_mutex_lock(&c->mu);
    *out = c->info;
    out->flood_left = c->flood_left;
    pthread_mutex_unlock(&c->mu);
}

/* Move to state `to` for reason (may be NULL), with a STATE event (lock held). */
static void transition(gn_core *c, const char *to, const char *reason)
{
    push_locked(c, gn_proto_event_state(c->run, c->info.state, to, reason));
    snprintf(c->info.state, sizeof c->info.state, "%s", to);
    snprintf(c->reason, sizeof c->reason, "%s", reason ? reason : "");
    if (c->run > 0 && c->run <= FAKE_MAX_RUNS)
        snprintf(c->run_state[c->run - 1], sizeof c->run_state[0], "%s", to);
}

static int is(const gn_core *c, const char *state)
{
    return strcmp(c->info.state, state) == 0;
}

static int active(const gn_core *c)
{
    return is(c, GN_STATE_RUNNING) || is(c, GN_STATE_PAUSED) || is(c, GN_STATE_SUSPENDED);
}

/* Whether the n bytes at s contain the string w. */
static int contains(const char *s, size_t n, const char *w)
{
    size_t m = strlen(w);
    for (size_t k = 0; k + m <= n; k++)
        if (memcmp(s + k, w, m) == 0)
            return 1;
    return 0;
}

int gn_core_submit(gn_core *c, const char *plan_json, size_t len, double start_at,
                   long long *run, gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int rc = 0;
    c->info.submits++;
    if (active(c))
        rc = gn_err_set(e, GN_ESTATE, GN_CORE_MSG_BUSY, c->run, c->info.state);
    else if (contains(plan_json, len, "\"fatal\""))
        rc = gn_err_set(e, GN_EINVAL, GN_CORE_MSG_PLAN, "$.sample.name", "a fatal problem");
    else if (c->nruns >= FAKE_MAX_RUNS)
        rc = gn_err_set(e, GN_ERANGE, "too many runs for the fake");
    if (!rc) {
        size_t n = len < sizeof c->info.last_plan - 1 ? len : sizeof c->info.last_plan - 1;
        memcpy(c->info.last_plan, plan_json, n);
        c->info.last_plan[n] = '\0';
        c->info.last_plan_len = len;
        c->info.last_start_at = start_at;
        c->start_at = start_at;
        *run = c->run = ++c->nruns;
        c->step = 0;
        c->steps = 100;
        c->samples = 0;
        transition(c, GN_STATE_RUNNING, isnan(start_at) ? GN_CORE_WHY_SUBMITTED : GN_CORE_WHY_WAITING);
    }
    pthread_mutex_unlock(&c->mu);
    return rc;
}

int gn_core_submit_start(gn_core *c, const char *plan_json, size_t len, double start_at,
                         gn_err *e)
{
    gn_err se;
    gn_err_clear(&se);
    long long run = 0;
    int rc = gn_core_submit(c, plan_json, len, start_at, &run, &se);
    if (rc == GN_ESTATE) /* refused before any work, as the real core does */
        return gn_err_set(e, rc, "%s", se.msg);
    pthread_mutex_lock(&c->mu);
    c->sub_done = 1;
    c->sub_rc = rc;
    c->sub_run = run;
    c->sub_err = se;
    pthread_mutex_unlock(&c->mu);
    return 0;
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
    }
    pthread_mutex_unlock(&c->mu);
    return got;
}

int gn_core_pause(gn_core *c, int immediate, gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int rc = 0;
    c->info.pauses++;
    if (!is(c, GN_STATE_RUNNING) && !is(c, GN_STATE_SUSPENDED)) {
        rc = gn_err_set(e, GN_ESTATE, GN_CORE_MSG_NO_PAUSE, c->info.state);
    } else {
        c->info.last_immediate = immediate;
        transition(c, GN_STATE_PAUSED, immediate ? GN_CORE_WHY_PAUSED_NOW : GN_CORE_WHY_PAUSED);
    }
    pthread_mutex_unlock(&c->mu);
    return rc;
}

int gn_core_resume(gn_core *c, gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int rc = 0;
    c->info.resumes++;
    if (!is(c, GN_STATE_PAUSED))
        rc = gn_err_set(e, GN_ESTATE, GN_CORE_MSG_NO_RESUME, c->info.state);
    else
        transition(c, GN_STATE_RUNNING, GN_CORE_WHY_RESUMED);
    pthread_mutex_unlock(&c->mu);
    return rc;
}

int gn_core_abort(gn_core *c, gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int rc = 0;
    c->info.aborts++;
    if (!active(c))
        rc = gn_err_set(e, GN_ESTATE, GN_CORE_MSG_NO_ABORT, c->info.state);
    else
        transition(c, GN_STATE_ABORTED, GN_CORE_WHY_ABORTED);
    pthread_mutex_unlock(&c->mu);
    return rc;
}

void gn_core_status_get(gn_core *c, gn_core_status *st)
{
    pthread_mutex_lock(&c->mu);
    c->info.statuses++;
    memset(st, 0, sizeof *st);
    snprintf(st->state, sizeof st->state, "%s", c->info.state);
    snprintf(st->reason, sizeof st->reason, "%s", c->reason);
    st->run = c->run;
    st->step = c->step;
    st->steps = c->steps;
    st->samples = c->samples;
    st->progress = c->steps ? (double)c->step / (double)c->steps : NAN;
    st->eta_s = c->run ? c->eta_s : NAN;
    if (c->run)
        snprintf(st->current, sizeof st->current, "track %ld of %ld", c->step + 1, c->steps);
    snprintf(st->last_event, sizeof st->last_event, "%s", c->run ? "state changed" : "");
    st->clock = 12.5;
    st->start_at = c->start_at;
    pthread_mutex_unlock(&c->mu);
}

int gn_core_runs_json(gn_core *c, json_t **runs, gn_err *e)
{
    pthread_mutex_lock(&c->mu);
    int rc = 0;
    c->info.runs_calls++;
    *runs = NULL;
    if (c->runs_fail) {
        rc = gn_err_set(e, GN_EDB, "session.db: database is locked");
    } else {
        json_t *a = json_array();
        for (long long k = 0; k < c->nruns; k++)
            json_array_append_new(
                a, json_pack("{s:I,s:s,s:s,s:s,s:s,s:s,s:I,s:I}", "id", (json_int_t)(k + 1),
                             "uuid", "00000000-0000-4000-8000-000000000000", "created",
                             "2025-03-01T18:00:00Z", "origin", "goniod", "state",
                             c->run_state[k], "sample_name", "grey felt", "streams",
                             (json_int_t)3, "samples", (json_int_t)(1000 * (k + 1))));
        if (c->runs_null)
            json_array_append_new(a, json_pack("{s:I,s:n}", "id", (json_int_t)99, "uuid"));
        *runs = a;
    }
    pthread_mutex_unlock(&c->mu);
    return rc;
}

int gn_core_event_fd(gn_core *c)
{
    return c->pipe[0];
}

/* One synthetic flood event (lock held). */
static json_t *flood_event(gn_core *c)
{
    char *detail = malloc(c->flood_bytes + 1);
    if (!detail)
        return NULL;
    memset(detail, 'x', c->flood_bytes);
    detail[c->flood_bytes] = '\0';
    char kind[32];
    snprintf(kind, sizeof kind, "flood %ld", c->flood_seq++);
    json_t *ev = gn_proto_event_event(c->run, kind, detail);
    free(detail);
    c->flood_left--;
    return ev;
}

int gn_core_next_event(gn_core *c, json_t **ev)
{
    pthread_mutex_lock(&c->mu);
    *ev = NULL;
    if (json_array_size(c->queue)) {
        *ev = json_incref(json_array_get(c->queue, 0));
        json_array_remove(c->queue, 0);
    } else if (c->flood_left > 0) {
        *ev = flood_event(c);
    }
    if (!json_array_size(c->queue) && c->flood_left <= 0 && c->signalled) {
        char b[16];
        while (read(c->pipe[0], b, sizeof b) > 0)
            ;
        c->signalled = 0;
    }
    pthread_mutex_unlock(&c->mu);
    return *ev ? 1 : 0;
}
