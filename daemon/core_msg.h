/* core_msg.h — the refusal messages of goniod's core (daemon/core.c) as printf formats, in
 * one place so the scripted core of the server tests (tests/daemon/fake_core.c) says what
 * the real one says; tests/core/test_core.c checks the real core's messages against them. */
#ifndef GN_CORE_MSG_H
#define GN_CORE_MSG_H

#define GN_CORE_MSG_BUSY "run %lld is %s: one run at a time"  /* run, state */
#define GN_CORE_MSG_PLAN "plan: %s: %s"                       /* JSON path, problem */
#define GN_CORE_MSG_NO_PAUSE "nothing to pause (state %s)"
#define GN_CORE_MSG_NO_RESUME "nothing to resume (state %s)"
#define GN_CORE_MSG_NO_ABORT "nothing to abort (state %s)"

#endif
