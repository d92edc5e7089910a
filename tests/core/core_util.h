/* core_util.h — shared helpers of the daemon core tests: load a plan file from etc/,
 * wait for a state, and count what the database holds. */
#ifndef GN_CORE_UTIL_H
#define GN_CORE_UTIL_H

#include "daemon.h"
#include "db_util.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static inline char *slurp_file(const char *path, size_t *len)
{
    *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    *len = fread(b, 1, (size_t)n, f);
    b[*len] = 0;
    fclose(f);
    return b;
}

static inline void nap(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

/* Poll until the core's state is `want` (or one of the terminal states); 0 on success. */
static inline int wait_state(gn_core *c, const char *want, double timeout_s)
{
    for (double t = 0; t < timeout_s; t += 0.005) {
        gn_core_status st;
        gn_core_status_get(c, &st);
        if (strcmp(st.state, want) == 0)
            return 0;
        if (strcmp(want, st.state) && (!strcmp(st.state, GN_STATE_FAILED) ||
                                       !strcmp(st.state, GN_STATE_ABORTED))) {
            fprintf(stderr, "state %s (%s), wanted %s\n", st.state, st.reason, want);
            return -1;
        }
        nap(0.005);
    }
    return -1;
}

#endif
