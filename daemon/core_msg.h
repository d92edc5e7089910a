/* core_msg.h — the refusal messages of goniod's core (daemon/core.c) as printf formats and
 * the reasons of its operator-driven state changes (core.c, seq.c), in one place so the
 * scripted core of the server tests (tests/daemon/fake_core.c) says what the real one
 * says; tests/core/test_core.c checks the real core's texts against them. */
#ifndef GN_CORE_MSG_H
#define GN_CORE_MSG_H

#define GN_CORE_MSG_BUSY "run %lld is %s: one run at a time"  /* run, state */
#define GN_CORE_MSG_PLAN "plan: %s: %s"                       /* JSON path, problem */
#define GN_CORE_MSG_NO_PAUSE "nothing to pause (state %s)"
#define GN_CORE_MSG_NO_RESUME "nothing to resume (state %s)"
#define GN_CORE_MSG_NO_ABORT "nothing to abort (state %s)"

/* Reasons of STATE changes (the status "reason" and the STATE event's). */
#define GN_CORE_WHY_SUBMITTED "submitted"
#define GN_CORE_WHY_WAITING "submitted, waiting for start_at"
#define GN_CORE_WHY_PAUSED "paused"
#define GN_CORE_WHY_PAUSED_NOW "paused (immediate)"
#define GN_CORE_WHY_RESUMED "resumed"
#define GN_CORE_WHY_ABORTED "aborted"
#define GN_CORE_WHY_DONE "all steps measured"

#endif
