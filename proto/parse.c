/* parse.c — from one received line to a checked message: JSON syntax (duplicate keys
 * rejected, errors placed by line and column), the envelope every message shares (an
 * object with a string "class" and maybe an integer "id"), and for requests the strict
 * per-class check of fields.c. */
#include "proto_int.h"

#include <stdio.h>

/* Load line as JSON, any top-level value, so "not an object" gets our own message. */
static int load(const char *line, size_t len, json_t **out, gn_err *e)
{
    json_error_t je;
    *out = json_loadb(line, len, JSON_REJECT_DUPLICATES | JSON_DECODE_ANY, &je);
    if (!*out)
        return gn_err_set(e, GN_EFORMAT, "$: invalid JSON at line %d column %d: %s", je.line,
                          je.column, je.text);
    if (!json_is_object(*out)) {
        int rc =
            gn_err_set(e, GN_EFORMAT, "$: expected an object, got %s", gn_proto_type_name(*out));
        json_decref(*out);
        *out = NULL;
        return rc;
    }
    return 0;
}

/* The "id" of msg: 1 and *id if it is an integer >= 0, 0 if absent, GN_EFORMAT if wrong. */
static int get_id(json_t *msg, long long *id, gn_err *e)
{
    json_t *v = json_object_get(msg, "id");
    if (!v)
        return 0;
    if (json_is_integer(v) && json_integer_value(v) < 0)
        return gn_err_set(e, GN_EFORMAT, "$.id: expected an integer >= 0, got %lld",
                          (long long)json_integer_value(v));
    if (!json_is_integer(v))
        return gn_err_set(e, GN_EFORMAT, "$.id: expected an integer >= 0, got %s",
                          gn_proto_type_name(v));
    *id = json_integer_value(v);
    return 1;
}

/* The "class" string of msg, or GN_EFORMAT when it is missing or not a string. */
static int get_class(json_t *msg, const char **name, gn_err *e)
{
    json_t *v = json_object_get(msg, "class");
    if (!v)
        return gn_err_set(e, GN_EFORMAT, "$.class: missing (every message names its class)");
    if (!json_is_string(v))
        return gn_err_set(e, GN_EFORMAT, "$.class: expected a string, got %s",
                          gn_proto_type_name(v));
    *name = json_string_value(v);
    return 0;
}

/* Checks a request in the documented order; *id is set as soon as it is known valid. */
static int check_request(json_t *msg, int *cls, long long *id, gn_err *e)
{
    gn_err ignore = {0};
    long long v = -1;
    if (get_id(msg, &v, &ignore) == 1)
        *id = v;

    const char *name = NULL;
    int rc = get_class(msg, &name, e);
    if (rc)
        return rc;
    char q[GN_PROTO_QUOTE_MAX * 6 + 16];
    *cls = gn_proto_class_lookup(name);
    if (*cls == GN_PROTO_UNKNOWN)
        return gn_err_set(e, GN_EFORMAT, "$.class: unknown request class %s",
                          gn_proto_quote(q, sizeof q, name));
    if (!gn_proto_class_is_request(*cls))
        return gn_err_set(e, GN_EFORMAT, "$.class: %s is not a request",
                          gn_proto_quote(q, sizeof q, name));

    rc = get_id(msg, &v, e);
    if (rc < 0)
        return rc;
    if (rc == 0)
        return gn_err_set(e, GN_EFORMAT, "$.id: missing (every request carries an integer id)");
    return gn_proto_check_fields(msg, *cls, e);
}

int gn_proto_parse_request(const char *line, size_t len, json_t **msg, int *cls, long long *id,
                           gn_err *e)
{
    *msg = NULL;
    *cls = GN_PROTO_UNKNOWN;
    *id = -1;
    json_t *m;
    int rc = load(line, len, &m, e);
    if (rc)
        return rc;
    rc = check_request(m, cls, id, e);
    if (rc) {
        json_decref(m);
        *cls = GN_PROTO_UNKNOWN;
        return rc;
    }
    *msg = m;
    return 0;
}

int gn_proto_parse_message(const char *line, size_t len, json_t **msg, int *cls, long long *id,
                           gn_err *e)
{
    *msg = NULL;
    *cls = GN_PROTO_UNKNOWN;
    *id = -1;
    json_t *m;
    const char *name = NULL;
    int rc = load(line, len, &m, e);
    if (rc)
        return rc;
    if ((rc = get_class(m, &name, e)) != 0 || (rc = get_id(m, id, e)) < 0) {
        json_decref(m);
        *id = -1;
        return rc;
    }
    *cls = gn_proto_class_lookup(name);
    *msg = m;
    return 0;
}
