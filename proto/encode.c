/* encode.c — one message to one line: checks the rules a sender must keep (an object with
 * a string "class", no null anywhere, at most GN_PROTO_MAX_LINE bytes), then dumps compact
 * JSON (strings keep control characters escaped, so the only "\n" is the terminator). */
#include "proto_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PATH_MAX_LEN 256

/* GN_EINVAL naming the first null below v, whose path is path (a buffer of
 * PATH_MAX_LEN bytes, restored on return); 0 when there is none. */
static int find_null(const json_t *v, char *path, gn_err *e)
{
    size_t at = strlen(path);
    int rc = 0;
    if (json_is_null(v))
        return gn_err_set(e, GN_EINVAL, "%s: null is never sent (leave the field out)", path);
    if (json_is_object(v)) {
        const char *k;
        json_t *c;
        json_object_foreach((json_t *)v, k, c)
        {
            snprintf(path + at, PATH_MAX_LEN - at, ".%s", k);
            if ((rc = find_null(c, path, e)) != 0)
                break;
        }
    } else if (json_is_array(v)) {
        size_t i;
        json_t *c;
        json_array_foreach(v, i, c)
        {
            snprintf(path + at, PATH_MAX_LEN - at, "[%zu]", i);
            if ((rc = find_null(c, path, e)) != 0)
                break;
        }
    }
    path[at] = '\0';
    return rc;
}

int gn_proto_encode(const json_t *msg, char **line, size_t *len, gn_err *e)
{
    *line = NULL;
    *len = 0;
    if (!msg)
        return gn_err_set(e, GN_EINVAL, "message: not built (out of memory?)");
    if (!gn_proto_class_of(msg))
        return gn_err_set(e, GN_EINVAL,
                          "$.class: a message must be an object with a string "
                          "class");
    char path[PATH_MAX_LEN] = "$";
    int rc = find_null(msg, path, e);
    if (rc)
        return rc;
    size_t flags = JSON_COMPACT;
    size_t n = json_dumpb(msg, NULL, 0, flags);
    if (n == 0)
        return gn_err_set(e, GN_EINVAL, "%s message: cannot be encoded", gn_proto_class_of(msg));
    if (n > GN_PROTO_MAX_LINE)
        return gn_err_set(e, GN_ERANGE, "%s message: %zu bytes exceed the %d-byte line limit",
                          gn_proto_class_of(msg), n, GN_PROTO_MAX_LINE);
    char *buf = malloc(n + 2);
    if (!buf)
        return gn_err_set(e, GN_ENOMEM, "%s message: out of memory", gn_proto_class_of(msg));
    if (json_dumpb(msg, buf, n, flags) != n) {
        free(buf);
        return gn_err_set(e, GN_EINVAL, "%s message: cannot be encoded", gn_proto_class_of(msg));
    }
    buf[n] = '\n';
    buf[n + 1] = '\0';
    *line = buf;
    *len = n + 1;
    return 0;
}
