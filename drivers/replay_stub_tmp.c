/* replay_stub_tmp.c — TEMPORARY until drivers/replay.c lands. */
#include "drivers.h"
static const gn_driver *const none[1] = {NULL};
static const gn_registry empty = {none, 0};
const gn_registry *gn_replay_registry(void) { return &empty; }
