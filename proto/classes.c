/* classes.c — the table of message classes: wire names, which ones a client may send as
 * requests, and the lookup from a message's "class" string. */
#include "proto.h"

#include <string.h>

static const char *const names[GN_PROTO_NCLASSES] = {
    [GN_PROTO_VERSION] = "VERSION",     [GN_PROTO_STATUS] = "STATUS",
    [GN_PROTO_SUBMIT] = "SUBMIT",       [GN_PROTO_PAUSE] = "PAUSE",
    [GN_PROTO_RESUME] = "RESUME",       [GN_PROTO_ABORT] = "ABORT",
    [GN_PROTO_RUNS] = "RUNS",           [GN_PROTO_WATCH] = "WATCH",
    [GN_PROTO_SUBMITTED] = "SUBMITTED", [GN_PROTO_OK] = "OK",
    [GN_PROTO_ERROR] = "ERROR",         [GN_PROTO_STATE] = "STATE",
    [GN_PROTO_PROGRESS] = "PROGRESS",   [GN_PROTO_EVENT] = "EVENT",
};

const char *gn_proto_class_name(int cls)
{
    if (cls <= GN_PROTO_UNKNOWN || cls >= GN_PROTO_NCLASSES)
        return NULL;
    return names[cls];
}

int gn_proto_class_lookup(const char *name)
{
    if (!name)
        return GN_PROTO_UNKNOWN;
    for (int k = GN_PROTO_UNKNOWN + 1; k < GN_PROTO_NCLASSES; k++)
        if (strcmp(names[k], name) == 0)
            return k;
    return GN_PROTO_UNKNOWN;
}

int gn_proto_class_is_request(int cls)
{
    return cls >= GN_PROTO_STATUS && cls <= GN_PROTO_WATCH;
}

const char *gn_proto_class_of(const json_t *msg)
{
    json_t *c = json_is_object(msg) ? json_object_get(msg, "class") : NULL;
    return json_is_string(c) ? json_string_value(c) : NULL;
}
