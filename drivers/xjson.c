/* xjson.c — the JSON encoding of device exchanges (see xjson.h for the shapes): one
 * place for what record.c writes and replay.c reads, so the two cannot drift apart. */
#include "xjson.h"

#include <math.h>
#include <string.h>

json_t *gn_xj_num(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

char *gn_xj_dump(const json_t *o)
{
    return json_dumps(o, JSON_COMPACT | JSON_REAL_PRECISION(17));
}

/* Set o[key] = v (stealing v); on failure o is released and NULL returned, so calls
 * can be chained: o = put(o, "a", ...); o = put(o, "b", ...). */
static json_t *put(json_t *o, const char *key, json_t *v)
{
    if (!o || !v || json_object_set_new(o, key, v)) {
        if (!o)
            json_decref(v);
        json_decref(o);
        return NULL;
    }
    return o;
}

json_t *gn_xj_obj1(const char *key, json_t *v)
{
    return put(json_object(), key, v);
}

json_t *gn_xj_req_limits(double vmax, double amax)
{
    json_t *o = put(json_object(), "vmax", gn_xj_num(vmax));
    return put(o, "amax", gn_xj_num(amax));
}

json_t *gn_xj_req_profile(double t0, double dt, const double *pos, size_t n)
{
    json_t *a = json_array();
    for (size_t k = 0; a && k < n; k++)
        if (json_array_append_new(a, gn_xj_num(pos[k]))) {
            json_decref(a);
            a = NULL;
        }
    json_t *o = put(json_object(), "t0", gn_xj_num(t0));
    o = put(o, "dt", gn_xj_num(dt));
    return put(o, "pos", a);
}

json_t *gn_xj_req_cfg(const gn_detector_cfg *c)
{
    json_t *o = put(json_object(), "gain", json_integer(c->gain));
    o = put(o, "integ", gn_xj_num(c->integ));
    return put(o, "rate_hz", gn_xj_num(c->rate_hz));
}

json_t *gn_xj_axis_status(const gn_axis_status *st)
{
    json_t *o = put(json_object(), "position", gn_xj_num(st->position));
    o = put(o, "velocity", gn_xj_num(st->velocity));
    o = put(o, "flags", json_integer(st->flags));
    return put(o, "done_at", gn_xj_num(st->done_at));
}

json_t *gn_xj_source_status(const gn_source_status *st)
{
    json_t *o = put(json_object(), "flags", json_integer(st->flags));
    o = put(o, "power", gn_xj_num(st->power));
    return put(o, "on_for", gn_xj_num(st->on_for));
}

json_t *gn_xj_reading(const gn_reading *r)
{
    json_t *o = put(json_object(), "t", gn_xj_num(r->t));
    o = put(o, "value", gn_xj_num(r->value));
    o = put(o, "gain", json_integer(r->gain));
    o = put(o, "integ", gn_xj_num(r->integ));
    return put(o, "flags", json_integer(r->flags));
}

json_t *gn_xj_readings(const gn_reading *r, size_t n)
{
    json_t *a = json_array();
    for (size_t k = 0; a && k < n; k++)
        if (json_array_append_new(a, gn_xj_reading(&r[k]))) {
            json_decref(a);
            a = NULL;
        }
    return gn_xj_obj1("readings", a);
}

int gn_xj_same(const json_t *a, const json_t *b)
{
    if (!a || !b)
        return a == b;
    if (json_is_integer(a) && json_is_integer(b))
        return json_integer_value(a) == json_integer_value(b);
    if (json_is_number(a) && json_is_number(b))
        return json_number_value(a) == json_number_value(b);
    if (json_typeof(a) != json_typeof(b))
        return 0;
    if (json_is_object(a)) {
        if (json_object_size(a) != json_object_size(b))
            return 0;
        const char *key;
        json_t *v;
        json_object_foreach((json_t *)a, key, v)
        {
            if (!gn_xj_same(v, json_object_get(b, key)))
                return 0;
        }
        return 1;
    }
    if (json_is_array(a)) {
        if (json_array_size(a) != json_array_size(b))
            return 0;
        for (size_t k = 0; k < json_array_size(a); k++)
            if (!gn_xj_same(json_array_get(a, k), json_array_get(b, k)))
                return 0;
        return 1;
    }
    return json_equal((json_t *)a, (json_t *)b);
}

int gn_xj_get_real(const json_t *o, const char *key, double *v, gn_err *e)
{
    const json_t *x = json_object_get(o, key);
    if (json_is_null(x)) {
        *v = NAN;
        return 0;
    }
    if (!json_is_number(x))
        return gn_err_set(e, GN_EFORMAT, "field \"%s\": %s", key, x ? "not a number" : "missing");
    *v = json_number_value(x);
    return 0;
}

int gn_xj_get_int(const json_t *o, const char *key, long long *v, gn_err *e)
{
    const json_t *x = json_object_get(o, key);
    if (!json_is_integer(x))
        return gn_err_set(e, GN_EFORMAT, "field \"%s\": %s", key, x ? "not an integer" : "missing");
    *v = (long long)json_integer_value(x);
    return 0;
}

/* An integer field that must fit in [lo, hi]. */
static int get_ranged(const json_t *o, const char *key, long long lo, long long hi, long long *v,
                      gn_err *e)
{
    int rc = gn_xj_get_int(o, key, v, e);
    if (!rc && (*v < lo || *v > hi))
        return gn_err_set(e, GN_EFORMAT, "field \"%s\": %lld out of range", key, *v);
    return rc;
}

int gn_xj_get_axis_status(const json_t *o, gn_axis_status *st, gn_err *e)
{
    long long f = 0;
    gn_axis_status s;
    int rc;
    if ((rc = gn_xj_get_real(o, "position", &s.position, e)) ||
        (rc = gn_xj_get_real(o, "velocity", &s.velocity, e)) ||
        (rc = get_ranged(o, "flags", 0, 0xffffffffLL, &f, e)) ||
        (rc = gn_xj_get_real(o, "done_at", &s.done_at, e)))
        return rc;
    s.flags = (unsigned)f;
    *st = s;
    return 0;
}

int gn_xj_get_source_status(const json_t *o, gn_source_status *st, gn_err *e)
{
    long long f = 0;
    gn_source_status s;
    int rc;
    if ((rc = get_ranged(o, "flags", 0, 0xffffffffLL, &f, e)) ||
        (rc = gn_xj_get_real(o, "power", &s.power, e)) ||
        (rc = gn_xj_get_real(o, "on_for", &s.on_for, e)))
        return rc;
    s.flags = (unsigned)f;
    *st = s;
    return 0;
}

int gn_xj_get_reading(const json_t *o, gn_reading *r, gn_err *e)
{
    if (!json_is_object(o))
        return gn_err_set(e, GN_EFORMAT, "a reading is not an object");
    long long g = 0, f = 0;
    gn_reading x;
    int rc;
    if ((rc = gn_xj_get_real(o, "t", &x.t, e)) || (rc = gn_xj_get_real(o, "value", &x.value, e)) ||
        (rc = get_ranged(o, "gain", -1, 1000, &g, e)) ||
        (rc = gn_xj_get_real(o, "integ", &x.integ, e)) ||
        (rc = get_ranged(o, "flags", 0, 0xffffffffLL, &f, e)))
        return rc;
    x.gain = (int)g;
    x.flags = (unsigned)f;
    for (int k = 0; k < 4; k++)
        x.ax[k] = NAN;
    x.monitor = NAN;
    *r = x;
    return 0;
}

int gn_xj_get_readings(const json_t *o, gn_reading *buf, size_t cap, size_t *n, gn_err *e)
{
    const json_t *a = json_object_get(o, "readings");
    if (!json_is_array(a))
        return gn_err_set(e, GN_EFORMAT, "field \"readings\": %s", a ? "not an array" : "missing");
    size_t m = json_array_size(a);
    if (m > cap)
        return gn_err_set(e, GN_EFORMAT, "%zu readings recorded, room for %zu", m, cap);
    for (size_t k = 0; k < m; k++) {
        gn_err in;
        gn_err_clear(&in);
        int rc = gn_xj_get_reading(json_array_get(a, k), &buf[k], &in);
        if (rc)
            return gn_err_set(e, rc, "reading %zu: %s", k, in.msg);
    }
    *n = m;
    return 0;
}
