/* server_status.c — the STATUS reply: the core's status (gn_core_status) as protocol
 * fields. Unknown values are left out, never sent as null: NAN numbers, empty strings,
 * run 0. Times the operator reads (start_at) are UTC "YYYY-MM-DDTHH:MM:SSZ". */
#include "server_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Add a string field unless s is empty. A string that is not valid UTF-8 is sent with its
 * non-ASCII bytes replaced by '?', rather than dropped. 0, or -1 when out of memory. */
static int put_str(json_t *m, const char *key, const char *s, size_t cap)
{
    size_t n = strnlen(s, cap);
    if (!n)
        return 0;
    json_t *v = json_stringn(s, n);
    if (!v) {
        char *copy = malloc(n + 1);
        if (!copy)
            return -1;
        for (size_t k = 0; k < n; k++)
            copy[k] = (unsigned char)s[k] < 0x80 ? s[k] : '?';
        copy[n] = '\0';
        v = json_stringn(copy, n);
        free(copy);
    }
    return v && json_object_set_new(m, key, v) == 0 ? 0 : -1;
}

static int put_int(json_t *m, const char *key, long long v)
{
    return json_object_set_new(m, key, json_integer(v)) == 0 ? 0 : -1;
}

/* A number field, left out unless finite. */
static int put_num(json_t *m, const char *key, double v)
{
    if (!isfinite(v))
        return 0;
    return json_object_set_new(m, key, json_real(v)) == 0 ? 0 : -1;
}

/* Unix time t as a UTC timestamp field, left out unless finite and in years 0000-9999. */
static int put_utc(json_t *m, const char *key, double t)
{
    char buf[32];
    if (!isfinite(t) || fabs(t) > 1e15 || gn_proto_format_utc((long long)floor(t), buf, sizeof buf,
                                                              NULL) != 0)
        return 0;
    return json_object_set_new(m, key, json_string(buf)) == 0 ? 0 : -1;
}

json_t *gn_srv_status_reply(gn_core *core, long long id)
{
    gn_core_status st;
    memset(&st, 0, sizeof st);
    st.eta_s = st.progress = st.clock = st.start_at = NAN;
    gn_core_status_get(core, &st);
    json_t *m = gn_proto_reply("STATUS", id);
    if (!m)
        return NULL;
    int bad = put_str(m, "state", st.state[0] ? st.state : GN_STATE_IDLE, sizeof st.state);
    bad |= put_str(m, "reason", st.reason, sizeof st.reason);
    if (st.run > 0) {
        bad |= put_int(m, "run", st.run);
        bad |= put_int(m, "step", st.step);
        bad |= put_int(m, "steps", st.steps);
        bad |= put_int(m, "samples", st.samples);
    }
    bad |= put_num(m, "progress", st.progress);
    bad |= put_num(m, "eta_s", st.eta_s >= 0 ? st.eta_s : NAN);
    bad |= put_str(m, "current", st.current, sizeof st.current);
    bad |= put_str(m, "last_event", st.last_event, sizeof st.last_event);
    bad |= put_num(m, "clock", st.clock);
    bad |= put_utc(m, "start_at", st.start_at);
    if (bad) {
        json_decref(m);
        return NULL;
    }
    return m;
}
