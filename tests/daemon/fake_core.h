/* fake_core.h — a scripted stand-in for goniod's core (daemon.h "the core") so the
 * control server and the daemon subcommands of gonio can be tested without a sequencer:
 * a tiny state machine (idle → running ⇄ paused → aborted), canned runs, an event queue
 * signalled through a pipe, a lazy event flood, and failure switches. The server thread
 * calls the gn_core_* functions; the test thread drives it through these, all under a
 * mutex. */
#ifndef GN_FAKE_CORE_H
#define GN_FAKE_CORE_H

#include "daemon.h"
#include "proto.h"

#include <stddef.h>

/* What the fake saw, copied out under its lock. */
typedef struct fake_info {
    int submits, pauses, resumes, aborts, statuses, runs_calls;
    int last_immediate;     /* mode of the last successful pause */
    double last_start_at;   /* start_at of the last submit, NAN if none */
    char last_plan[4096];   /* plan text of the last submit (cut to fit) */
    size_t last_plan_len;
    long flood_left;        /* synthetic events not yet taken */
    char state[16];
} fake_info;

gn_core *fake_core_new(void);
void fake_core_free(gn_core *c);

/* Queue an event (stolen) and make the event fd readable. Thread-safe. */
void fake_core_push(gn_core *c, json_t *ev);

/* Queue n synthetic EVENT messages with a detail of detail_bytes characters each; they
 * are built lazily as the server drains them. */
void fake_core_flood(gn_core *c, long n, size_t detail_bytes);

/* Set the progress fields STATUS reports for the current run. */
void fake_core_progress(gn_core *c, long step, long steps, long long samples, double eta_s);

/* Failure switches: RUNS fails (GN_EDB), or answers with a null inside its list. */
void fake_core_runs_mode(gn_core *c, int fail, int with_null);

void fake_core_info(gn_core *c, fake_info *out);

#endif
