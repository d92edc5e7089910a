/* client.c — the client side of a connection: the banner check, request/reply matched by
 * id, the queue of events that arrive while a request waits, and teardown. Sockets are
 * opened in client_connect.c; the I/O lives in client_io.c. */
#include "proto_int.h"

#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define CLASS_SHOW 32 /* how much of a class name goes into an error message */

void gn_client_close(gn_client *c)
{
    if (!c)
        return;
    if (c->fd >= 0)
        close(c->fd);
    for (size_t k = 0; k < c->ev_count; k++)
        json_decref(c->ev[(c->ev_head + k) % GN_CLIENT_MAX_EVENTS]);
    free(c->ev);
    gn_lineq_free(&c->q);
    gn_clock_free(c->clock);
    free(c->name);
    free(c->release);
    free(c);
}

/* Queue an event (stolen), dropping the oldest when the ring is full. */
static void push_event(gn_client *c, json_t *ev)
{
    if (c->ev_count == GN_CLIENT_MAX_EVENTS) {
        json_decref(c->ev[c->ev_head]);
        c->ev_head = (c->ev_head + 1) % GN_CLIENT_MAX_EVENTS;
        c->ev_count--;
        c->dropped++;
    }
    c->ev[(c->ev_head + c->ev_count) % GN_CLIENT_MAX_EVENTS] = ev;
    c->ev_count++;
}

static json_t *pop_event(gn_client *c)
{
    if (!c->ev_count)
        return NULL;
    json_t *ev = c->ev[c->ev_head];
    c->ev_head = (c->ev_head + 1) % GN_CLIENT_MAX_EVENTS;
    c->ev_count--;
    return ev;
}

/* An integer field of the banner, or GN_EFORMAT naming it. */
static int banner_int(gn_client *c, json_t *b, const char *key, long long *v, gn_err *e)
{
    json_t *x = json_object_get(b, key);
    if (!json_is_integer(x))
        return gn_err_set(e, GN_EFORMAT, "%s: banner $.%s: expected an integer", c->name, key);
    *v = json_integer_value(x);
    return 0;
}

/* Read the VERSION banner and refuse another protocol major version. A daemon that turns
 * the connection away (at its client limit) sends an ERROR line instead: its message is
 * the error, "NAME: the daemon refused the connection: too many clients ...". */
static int check_banner(gn_client *c, double deadline, gn_err *e)
{
    json_t *b;
    int cls, rc;
    long long id, major = 0, minor = 0;
    rc = gn_client_read(c, deadline, &b, &cls, &id, e);
    if (rc == 0)
        return gn_err_set(e, GN_EIO, "%s: no banner from the daemon in time", c->name);
    if (rc < 0)
        return rc;
    json_t *rel = json_object_get(b, "release");
    const char *refusal = cls == GN_PROTO_ERROR ? json_string_value(json_object_get(b, "message"))
                                                : NULL;
    if (refusal) {
        char *m = gn_text_clean(refusal, GN_TEXT_TERMINAL);
        rc = gn_err_set(e, GN_ESTATE, "%s: the daemon refused the connection: %s", c->name,
                        m ? m : "(out of memory)");
        free(m);
    } else if (cls != GN_PROTO_VERSION)
        rc = gn_err_set(e, GN_EFORMAT, "%s: expected a VERSION banner, got class %.*s", c->name,
                        CLASS_SHOW, gn_proto_class_of(b));
    else if (!json_is_string(rel))
        rc = gn_err_set(e, GN_EFORMAT, "%s: banner $.release: expected a string", c->name);
    else if (!(rc = banner_int(c, b, "proto_major", &major, e)) &&
             !(rc = banner_int(c, b, "proto_minor", &minor, e)) && major != GN_PROTO_MAJOR)
        rc = gn_err_set(e, GN_ESTATE, "%s: the daemon speaks protocol %lld.%lld, this client %d.%d",
                        c->name, major, minor, GN_PROTO_MAJOR, GN_PROTO_MINOR);
    if (!rc) {
        c->proto_minor = minor < 0 ? 0 : minor > 1000000 ? 1000000 : (int)minor;
        if (!(c->release = strdup(json_string_value(rel))))
            rc = gn_err_set(e, GN_ENOMEM, "%s: out of memory", c->name);
    }
    json_decref(b);
    return rc;
}

int gn_client_start(gn_client **out, int fd, const char *name, gn_clock *clk, double deadline,
                    gn_err *e)
{
    *out = NULL;
    gn_client *c = calloc(1, sizeof *c);
    if (!c || !clk || !(c->name = strdup(name ? name : "daemon")) ||
        !(c->ev = calloc(GN_CLIENT_MAX_EVENTS, sizeof *c->ev))) {
        if (c) {
            free(c->name);
            free(c);
        }
        gn_clock_free(clk);
        close(fd);
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", name ? name : "daemon");
    }
    c->fd = fd;
    c->clock = clk;
    c->next_id = 1;
    gn_lineq_init(&c->q, GN_PROTO_MAX_LINE);
    int fl = fcntl(fd, F_GETFL);
    int rc = 0;
    if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0)
        rc = gn_err_set(e, GN_EIO, "%s: cannot make the socket non-blocking", c->name);
    if (!rc)
        rc = check_banner(c, deadline, e);
    if (rc) {
        gn_client_close(c);
        return rc;
    }
    *out = c;
    return 0;
}

int gn_client_connect_fd(gn_client **c, int fd, const char *name, double timeout_s, gn_err *e)
{
    gn_clock *clk = gn_clock_wall_new();
    double deadline = INFINITY;
    if (clk && timeout_s >= 0)
        deadline = gn_clock_now(clk) + timeout_s;
    return gn_client_start(c, fd, name, clk, deadline, e);
}

/* Stamp req with the next id, encode it and validate it as the daemon will. */
static int prepare(gn_client *c, json_t *req, long long id, char **line, size_t *len, gn_err *e)
{
    gn_err le = {0};
    json_t *chk = NULL;
    int cls;
    long long cid;
    if (json_object_set_new(req, "id", json_integer(id)))
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", c->name);
    int rc = gn_proto_encode(req, line, len, &le);
    if (!rc && (rc = gn_proto_parse_request(*line, *len - 1, &chk, &cls, &cid, &le)) != 0) {
        free(*line);
        *line = NULL;
    }
    if (rc)
        return gn_err_set(e, rc, "%s: request not sent: %s", c->name, le.msg);
    json_decref(chk);
    return 0;
}

/* The reply to request want (named cls_name) before deadline, queueing events. */
static int await_reply(gn_client *c, long long want, const char *cls_name, double timeout_s,
                       double deadline, json_t **reply, gn_err *e)
{
    for (;;) {
        json_t *m;
        int cls;
        long long id;
        int rc = gn_client_read(c, deadline, &m, &cls, &id, e);
        if (rc == 0)
            return gn_err_set(e, GN_EIO, "%s: no reply to %.*s within %g s", c->name, CLASS_SHOW,
                              cls_name, timeout_s);
        if (rc < 0)
            return rc;
        if (id == want || (id < 0 && cls == GN_PROTO_ERROR)) {
            if (cls != GN_PROTO_ERROR) {
                *reply = m;
                return 0;
            }
            json_t *msg = json_object_get(m, "message");
            rc = gn_err_set(e, GN_ESTATE, "%s: %.*s refused: %s", c->name, CLASS_SHOW, cls_name,
                            json_is_string(msg) ? json_string_value(msg) : "(no reason)");
            json_decref(m);
            return rc;
        }
        if (id < 0)
            push_event(c, m);
        else
            json_decref(m); /* a late reply to an earlier request that timed out */
    }
}

int gn_client_request(gn_client *c, json_t *req, json_t **reply, double timeout_s, gn_err *e)
{
    *reply = NULL;
    char cls_name[CLASS_SHOW + 1] = "request";
    if (!req)
        return gn_err_set(e, GN_ENOMEM, "%s: request not built (out of memory)", c->name);
    if (gn_proto_class_of(req))
        snprintf(cls_name, sizeof cls_name, "%s", gn_proto_class_of(req));
    double deadline = gn_client_deadline(c, timeout_s);
    long long id = c->next_id++;
    char *line = NULL;
    size_t len = 0;
    int rc = prepare(c, req, id, &line, &len, e);
    json_decref(req);
    if (rc)
        return rc;
    rc = gn_client_send(c, line, len, deadline, e);
    free(line);
    return rc ? rc : await_reply(c, id, cls_name, timeout_s, deadline, reply, e);
}

int gn_client_next_event(gn_client *c, json_t **ev, double timeout_s, gn_err *e)
{
    *ev = pop_event(c);
    if (*ev)
        return 1;
    double deadline = gn_client_deadline(c, timeout_s);
    for (;;) {
        json_t *m;
        int cls;
        long long id;
        int rc = gn_client_read(c, deadline, &m, &cls, &id, e);
        if (rc <= 0)
            return rc;
        if (id < 0) {
            *ev = m;
            return 1;
        }
        json_decref(m); /* a late reply to a request that timed out */
    }
}

long long gn_client_events_dropped(const gn_client *c)
{
    return c->dropped;
}

const char *gn_client_release(const gn_client *c)
{
    return c->release;
}

int gn_client_proto_minor(const gn_client *c)
{
    return c->proto_minor;
}

int gn_client_fd(const gn_client *c)
{
    return c->fd;
}
