/* server_req.c — the control server's request handler: one line in, exactly one reply
 * out, carrying the request's id. Requests are validated strictly by proto
 * (gn_proto_parse_request) and then carried out by the core (gn_core_*); anything that
 * fails becomes an ERROR reply with the reason, and the connection stays usable. A client
 * that sends nothing but garbage is told so and closed after GN_SERVER_MAX_ERRORS. */
#define GN_LOG_PREFIX "server"
#include "server_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Count a protocol error for c; at the limit, say so and close after the flush. */
static void protocol_error(gn_server *s, gn_srv_client *c)
{
    if (++c->errors < GN_SERVER_MAX_ERRORS)
        return;
    GN_LOG_WARN("%s: closed after %d consecutive protocol errors", c->name, c->errors);
    gn_srv_client_send(s, c,
                       gn_proto_error(-1, "%d consecutive protocol errors: closing the connection",
                                      c->errors),
                       -1);
    c->closing = 1;
}

/* An ERROR reply for id with the message in e (or the code's name). */
static json_t *refusal(long long id, const gn_err *e)
{
    return gn_proto_error(id, "%s", e->msg[0] ? e->msg : gn_strerror(e->code));
}

/* {"class":reply,"id":id,key:v} with v stolen; NULL when out of memory. */
static json_t *reply_with(const char *reply, long long id, const char *key, json_t *v)
{
    json_t *m = gn_proto_reply(reply, id);
    if (!m || !v || json_object_set_new(m, key, v)) {
        json_decref(m);
        return NULL;
    }
    return m;
}

/* SUBMIT: the plan object goes to the core as compact JSON text, start_at as Unix time.
 * The core compiles it on its own thread: the reply (SUBMITTED or ERROR) is sent by
 * gn_srv_submit_done when it is ready, so NULL here means "owed". */
static json_t *do_submit(gn_server *s, gn_srv_client *c, json_t *req, long long id, gn_err *e)
{
    double start_at = NAN;
    json_t *at = json_object_get(req, "start_at");
    if (at) {
        long long t;
        if (gn_proto_parse_utc(json_string_value(at), &t, e))
            return refusal(id, e);
        start_at = (double)t;
    }
    char *text = json_dumps(json_object_get(req, "plan"), JSON_COMPACT);
    if (!text) {
        gn_err_set(e, GN_ENOMEM, "SUBMIT: out of memory for the plan");
        return refusal(id, e);
    }
    if (s->submit_pending) {
        free(text);
        gn_err_set(e, GN_ESTATE, "another plan is being compiled: one run at a time");
        return refusal(id, e);
    }
    int rc = gn_core_submit_start(s->core, text, strlen(text), start_at, e);
    free(text);
    if (rc)
        return refusal(id, e);
    s->submit_pending = 1;
    s->submit_client = c->serial;
    s->submit_id = id;
    return NULL;
}

void gn_srv_submit_done(gn_server *s)
{
    if (!s->submit_pending)
        return;
    int rc = 0;
    long long run = 0;
    gn_err e = {0};
    if (!gn_core_submit_poll(s->core, &rc, &run, &e))
        return;
    s->submit_pending = 0;
    json_t *reply = rc ? refusal(s->submit_id, &e)
                       : reply_with("SUBMITTED", s->submit_id, "run", json_integer(run));
    for (size_t k = 0; k < s->ncl; k++)
        if (s->cl[k]->serial == s->submit_client && !s->cl[k]->dead) {
            gn_srv_client_send(s, s->cl[k], reply, s->submit_id);
            return;
        }
    json_decref(reply); /* the client left: the run (if any) is there all the same */
}

static json_t *do_runs(gn_server *s, long long id, gn_err *e)
{
    json_t *runs = NULL;
    if (gn_core_runs_json(s->core, &runs, e)) {
        json_decref(runs);
        return refusal(id, e);
    }
    if (!json_is_array(runs)) {
        json_decref(runs);
        gn_err_set(e, GN_EINVAL, "RUNS: the core gave no list of runs");
        return refusal(id, e);
    }
    return reply_with("RUNS", id, "runs", runs);
}

/* The reply to a valid request req of class cls. */
static json_t *dispatch(gn_server *s, gn_srv_client *c, json_t *req, int cls, long long id)
{
    gn_err e = {0};
    int rc;
    switch (cls) {
    case GN_PROTO_STATUS:
        return gn_srv_status_reply(s->core, id);
    case GN_PROTO_SUBMIT:
        return do_submit(s, c, req, id, &e);
    case GN_PROTO_PAUSE:
        rc = gn_core_pause(s->core,
                           strcmp(json_string_value(json_object_get(req, "mode")), "immediate") == 0,
                           &e);
        break;
    case GN_PROTO_RESUME:
        rc = gn_core_resume(s->core, &e);
        break;
    case GN_PROTO_ABORT:
        rc = gn_core_abort(s->core, &e);
        break;
    case GN_PROTO_RUNS:
        return do_runs(s, id, &e);
    case GN_PROTO_WATCH:
        c->watch = json_is_true(json_object_get(req, "enable"));
        rc = 0;
        break;
    default: /* the validator admits only the classes above */
        return gn_proto_error(id, "%s: not handled by this daemon", gn_proto_class_name(cls));
    }
    return rc ? refusal(id, &e) : gn_proto_reply("OK", id);
}

void gn_srv_handle_line(gn_server *s, gn_srv_client *c, const char *line, size_t len)
{
    json_t *req = NULL;
    int cls;
    long long id;
    gn_err e = {0};
    if (gn_proto_parse_request(line, len, &req, &cls, &id, &e)) {
        gn_srv_client_send(s, c, refusal(id, &e), id);
        protocol_error(s, c);
        return;
    }
    c->errors = 0;
    json_t *reply = dispatch(s, c, req, cls, id);
    json_decref(req);
    if (!reply && cls == GN_PROTO_SUBMIT && s->submit_pending && s->submit_id == id &&
        s->submit_client == c->serial)
        return; /* owed: gn_srv_submit_done replies */
    gn_srv_client_send(s, c, reply, id);
}

void gn_srv_handle_overlong(gn_server *s, gn_srv_client *c)
{
    gn_srv_client_send(s, c,
                       gn_proto_error(-1, "$: message longer than %d bytes (discarded)",
                                      GN_PROTO_MAX_LINE),
                       -1);
    protocol_error(s, c);
}
