/* build.c — constructors for the messages a daemon and a client send: requests, replies,
 * ERROR, the VERSION banner and the three event classes. Every builder puts "class" first
 * (jansson keeps insertion order) and leaves unknown or absent values out rather than
 * sending null. A NULL return means out of memory; gn_proto_encode reports it. */
#include "proto.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

/* Set key to v (stolen); on any failure free obj and return NULL, so calls can chain. */
static json_t *put(json_t *obj, const char *key, json_t *v)
{
    if (!obj) {
        json_decref(v);
        return NULL;
    }
    if (!v || json_object_set_new(obj, key, v)) {
        json_decref(obj);
        return NULL;
    }
    return obj;
}

/* A string field, or obj unchanged when s is NULL (absent, never null). */
static json_t *put_str(json_t *obj, const char *key, const char *s)
{
    return s ? put(obj, key, json_string(s)) : obj;
}

static json_t *with_class(const char *cls)
{
    return cls ? put(json_object(), "class", json_string(cls)) : NULL;
}

json_t *gn_proto_request(const char *cls)
{
    return with_class(cls);
}

json_t *gn_proto_event(const char *cls)
{
    return with_class(cls);
}

json_t *gn_proto_reply(const char *cls, long long id)
{
    json_t *m = with_class(cls);
    return id >= 0 ? put(m, "id", json_integer(id)) : m;
}

json_t *gn_proto_error(long long id, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0)
        return NULL;
    char *msg = malloc((size_t)n + 1);
    if (!msg)
        return NULL;
    va_start(ap, fmt);
    vsnprintf(msg, (size_t)n + 1, fmt, ap);
    va_end(ap);
    /* json_string refuses invalid UTF-8; keep the reply and say so rather than lose it. */
    json_t *s = json_string(msg);
    free(msg);
    if (!s)
        s = json_string("(error message was not valid UTF-8)");
    return put(gn_proto_reply("ERROR", id), "message", s);
}

json_t *gn_proto_banner(const char *release)
{
    json_t *m = put_str(with_class("VERSION"), "release", release ? release : "unknown");
    m = put(m, "proto_major", json_integer(GN_PROTO_MAJOR));
    return put(m, "proto_minor", json_integer(GN_PROTO_MINOR));
}

json_t *gn_proto_event_state(long long run, const char *from, const char *to, const char *reason)
{
    json_t *m = put(with_class("STATE"), "run", json_integer(run));
    m = put_str(m, "from", from);
    m = put_str(m, "to", to);
    return put_str(m, "reason", reason);
}

json_t *gn_proto_event_progress(long long run, long long step, long long steps, long long samples,
                                double eta_s)
{
    json_t *m = put(with_class("PROGRESS"), "run", json_integer(run));
    m = put(m, "step", json_integer(step));
    m = put(m, "steps", json_integer(steps));
    m = put(m, "samples", json_integer(samples));
    return isfinite(eta_s) && eta_s >= 0 ? put(m, "eta_s", json_real(eta_s)) : m;
}

json_t *gn_proto_event_event(long long run, const char *kind, const char *detail)
{
    json_t *m = put(with_class("EVENT"), "run", json_integer(run));
    m = put_str(m, "kind", kind);
    return put_str(m, "detail", detail);
}
