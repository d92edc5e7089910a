/* fields.c — the request schemas of protocol 1.0: which data fields each request class
 * takes, their exact types, which are required, and the defaults filled in for the
 * optional ones. Besides these, every request holds exactly "class" and "id". */
#include "proto_int.h"

#include <stdio.h>
#include <string.h>

enum kind { K_OBJECT, K_UTC, K_MODE, K_BOOL };

typedef struct field {
    const char *key;
    enum kind kind;
    int required;
} field;

#define END                                                                                        \
    {                                                                                              \
        NULL, K_OBJECT, 0                                                                          \
    }
static const field f_none[] = {END};
static const field f_submit[] = {{"plan", K_OBJECT, 1}, {"start_at", K_UTC, 0}, END};
static const field f_pause[] = {{"mode", K_MODE, 0}, END};
static const field f_watch[] = {{"enable", K_BOOL, 0}, END};

static const field *schema(int cls)
{
    switch (cls) {
    case GN_PROTO_SUBMIT: return f_submit;
    case GN_PROTO_PAUSE: return f_pause;
    case GN_PROTO_WATCH: return f_watch;
    default: return f_none;
    }
}

static const field *find(const field *fs, const char *key)
{
    for (; fs->key; fs++)
        if (strcmp(fs->key, key) == 0)
            return fs;
    return NULL;
}

/* "plan, start_at" or "no fields", for the unknown-key hint. */
static void list_keys(const field *fs, char *buf, size_t n)
{
    size_t o = 0;
    buf[0] = '\0';
    if (!fs->key) {
        snprintf(buf, n, "no fields");
        return;
    }
    for (; fs->key && o < n; fs++)
        o += (size_t)snprintf(buf + o, n - o, "%s%s", o ? ", " : "", fs->key);
}

/* Check one known field's value; path names it in the message. */
static int check_value(const field *f, json_t *v, const char *path, gn_err *e)
{
    char q[GN_PROTO_QUOTE_MAX * 6 + 16];
    switch (f->kind) {
    case K_OBJECT:
        if (!json_is_object(v))
            return gn_err_set(e, GN_EFORMAT, "%s: expected an object, got %s", path,
                              gn_proto_type_name(v));
        return 0;
    case K_UTC: {
        long long t;
        if (!json_is_string(v))
            return gn_err_set(e, GN_EFORMAT,
                              "%s: expected a UTC time \"YYYY-MM-DDTHH:MM:SSZ\", got %s", path,
                              gn_proto_type_name(v));
        if (gn_proto_parse_utc(json_string_value(v), &t, NULL))
            return gn_err_set(e, GN_EFORMAT,
                              "%s: expected a UTC time \"YYYY-MM-DDTHH:MM:SSZ\", got %s", path,
                              gn_proto_quote(q, sizeof q, json_string_value(v)));
        return 0;
    }
    case K_MODE: {
        const char *s = json_string_value(v);
        if (s && (strcmp(s, "deferred") == 0 || strcmp(s, "immediate") == 0))
            return 0;
        return gn_err_set(e, GN_EFORMAT, "%s: expected \"deferred\" or \"immediate\", got %s", path,
                          s ? gn_proto_quote(q, sizeof q, s) : gn_proto_type_name(v));
    }
    case K_BOOL:
        if (!json_is_boolean(v))
            return gn_err_set(e, GN_EFORMAT, "%s: expected true or false, got %s", path,
                              gn_proto_type_name(v));
        return 0;
    }
    return 0;
}

/* Defaults for optional fields the request left out. */
static int fill_defaults(json_t *msg, int cls, gn_err *e)
{
    int rc = 0;
    if (cls == GN_PROTO_PAUSE && !json_object_get(msg, "mode"))
        rc = json_object_set_new(msg, "mode", json_string("deferred"));
    else if (cls == GN_PROTO_WATCH && !json_object_get(msg, "enable"))
        rc = json_object_set_new(msg, "enable", json_true());
    return rc ? gn_err_set(e, GN_ENOMEM, "request defaults: out of memory") : 0;
}

int gn_proto_check_fields(json_t *msg, int cls, gn_err *e)
{
    const field *fs = schema(cls);
    const char *key;
    json_t *v;
    char path[GN_PROTO_QUOTE_MAX * 6 + 16];
    json_object_foreach(msg, key, v)
    {
        if (strcmp(key, "class") == 0 || strcmp(key, "id") == 0)
            continue;
        gn_proto_key_path(path, sizeof path, key);
        const field *f = find(fs, key);
        if (!f) {
            char keys[128];
            list_keys(fs, keys, sizeof keys);
            return gn_err_set(e, GN_EFORMAT, "%s: unknown key (%s takes %s)", path,
                              gn_proto_class_name(cls), keys);
        }
        int rc = check_value(f, v, path, e);
        if (rc)
            return rc;
    }
    for (const field *f = fs; f->key; f++)
        if (f->required && !json_object_get(msg, f->key))
            return gn_err_set(e, GN_EFORMAT, "$.%s: missing (%s requires it)", f->key,
                              gn_proto_class_name(cls));
    return fill_defaults(msg, cls, e);
}
