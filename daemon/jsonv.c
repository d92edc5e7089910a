/* jsonv.c — strict reading of JSON objects for plans and protocol messages: typed field
 * access that names the JSON path of every problem ("$.scan.peak_step: expected a number
 * > 0"), and a check that an object holds no key the schema does not know. */
#include "daemon_int.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int gn_jv_fail(gn_jv *v, const char *path, const char *fmt, const char *detail)
{
    char msg[256];
    snprintf(msg, sizeof msg, fmt, detail ? detail : "");
    return gn_err_set(v->e, GN_EFORMAT, "%s: %s: %s", v->name, path, msg);
}

void gn_jv_path(char *buf, size_t n, const char *parent, const char *key)
{
    snprintf(buf, n, "%s.%s", parent, key);
}

int gn_jv_known(gn_jv *v, json_t *obj, const char *path, const char *const *keys)
{
    if (!json_is_object(obj))
        return gn_jv_fail(v, path, "expected an object%s", NULL);
    const char *k;
    json_t *val;
    json_object_foreach(obj, k, val)
    {
        int ok = 0;
        for (const char *const *p = keys; *p; p++)
            if (strcmp(*p, k) == 0)
                ok = 1;
        if (!ok) {
            char sub[256];
            gn_jv_path(sub, sizeof sub, path, k);
            return gn_jv_fail(v, sub, "unknown key%s", NULL);
        }
    }
    return 0;
}

int gn_jv_num(gn_jv *v, json_t *obj, const char *path, const char *key, double lo, double hi,
              double dflt, double *out)
{
    json_t *x = json_object_get(obj, key);
    char sub[256];
    gn_jv_path(sub, sizeof sub, path, key);
    if (!x) {
        if (isnan(dflt))
            return gn_jv_fail(v, sub, "required number missing%s", NULL);
        *out = dflt;
        return 0;
    }
    if (!json_is_number(x))
        return gn_jv_fail(v, sub, "expected a number%s", NULL);
    double d = json_number_value(x);
    if (!(d >= lo && d <= hi)) {
        char range[96];
        snprintf(range, sizeof range, " in [%g, %g], found %g", lo, hi, d);
        return gn_jv_fail(v, sub, "expected a number%s", range);
    }
    *out = d;
    return 0;
}

int gn_jv_int(gn_jv *v, json_t *obj, const char *path, const char *key, long lo, long hi,
              long dflt, int required, long *out)
{
    json_t *x = json_object_get(obj, key);
    char sub[256];
    gn_jv_path(sub, sizeof sub, path, key);
    if (!x) {
        if (required)
            return gn_jv_fail(v, sub, "required integer missing%s", NULL);
        *out = dflt;
        return 0;
    }
    if (!json_is_integer(x))
        return gn_jv_fail(v, sub, "expected an integer%s", NULL);
    json_int_t d = json_integer_value(x);
    if (d < lo || d > hi) {
        char range[96];
        snprintf(range, sizeof range, " in [%ld, %ld], found %lld", lo, hi, (long long)d);
        return gn_jv_fail(v, sub, "expected an integer%s", range);
    }
    *out = (long)d;
    return 0;
}

int gn_jv_bool(gn_jv *v, json_t *obj, const char *path, const char *key, int dflt, int *out)
{
    json_t *x = json_object_get(obj, key);
    char sub[256];
    gn_jv_path(sub, sizeof sub, path, key);
    if (!x) {
        *out = dflt;
        return 0;
    }
    if (!json_is_boolean(x))
        return gn_jv_fail(v, sub, "expected true or false%s", NULL);
    *out = json_is_true(x);
    return 0;
}

int gn_jv_str(gn_jv *v, json_t *obj, const char *path, const char *key, int required,
              const char **out)
{
    json_t *x = json_object_get(obj, key);
    char sub[256];
    gn_jv_path(sub, sizeof sub, path, key);
    if (!x) {
        if (required)
            return gn_jv_fail(v, sub, "required string missing%s", NULL);
        *out = NULL;
        return 0;
    }
    if (!json_is_string(x))
        return gn_jv_fail(v, sub, "expected a string%s", NULL);
    *out = json_string_value(x);
    return 0;
}

int gn_jv_enum(gn_jv *v, json_t *obj, const char *path, const char *key,
               const char *const *names, int dflt, int *out)
{
    const char *s = NULL;
    int rc = gn_jv_str(v, obj, path, key, dflt < 0, &s);
    if (rc)
        return rc;
    if (!s) {
        *out = dflt;
        return 0;
    }
    for (int k = 0; names[k]; k++)
        if (strcmp(names[k], s) == 0) {
            *out = k;
            return 0;
        }
    char sub[256], list[256] = "";
    gn_jv_path(sub, sizeof sub, path, key);
    for (int k = 0; names[k]; k++) {
        strncat(list, k ? ", " : " one of ", sizeof list - strlen(list) - 1);
        strncat(list, names[k], sizeof list - strlen(list) - 1);
    }
    return gn_jv_fail(v, sub, "expected%s", list);
}
