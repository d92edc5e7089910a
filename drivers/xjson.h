/* xjson.h — the JSON shapes of one device exchange, shared by the recording wrapper
 * (record.c) and the replay drivers (replay.c) and by nothing else: how each op's
 * arguments become a request object and its results a response object, and back.
 *
 * Reals are written with 17 significant digits, so text → double is exact and a replay
 * hands back bit-identical results; NaN and ±inf are written as null and read back as
 * NaN. Integers (flags, gain, on/open, rc) are JSON integers. Requests by op:
 *   home, status, stop, state, read, stream_start, stream_stop: {}
 *   move_abs {"target"}        set_limits {"vmax","amax"}
 *   move_profile {"t0","dt","pos":[...]}
 *   set_on {"on"}  set_power {"power"}  set_open {"open"}
 *   configure {"gain","integ","rate_hz"}   stream_read {"cap"}
 * Responses (rc 0): {} for commands; axis status {"position","velocity","flags",
 * "done_at"}; source status {"flags","power","on_for"}; shutter state {"open"}; detector
 * read {"t","value","gain","integ","flags"}; stream_read {"readings":[reading, ...]};
 * monitor read {"value"}. rc != 0: {"error":"the driver's message"}. */
#ifndef GN_XJSON_H
#define GN_XJSON_H

#include "drivers.h"

#include <jansson.h>

/* A real as JSON (null when not finite). NULL only when out of memory. */
json_t *gn_xj_num(double v);

/* Compact text with 17 significant digits (malloc'd; NULL when out of memory). Does not
 * take the reference. */
char *gn_xj_dump(const json_t *o);

/* Request objects (new references; NULL when out of memory). */
json_t *gn_xj_obj1(const char *key, json_t *v); /* {key: v}; steals v */
json_t *gn_xj_req_limits(double vmax, double amax);
json_t *gn_xj_req_profile(double t0, double dt, const double *pos, size_t n);
json_t *gn_xj_req_cfg(const gn_detector_cfg *c);

/* Response objects. */
json_t *gn_xj_axis_status(const gn_axis_status *st);
json_t *gn_xj_source_status(const gn_source_status *st);
json_t *gn_xj_reading(const gn_reading *r);
json_t *gn_xj_readings(const gn_reading *r, size_t n);

/* Numbers equal as values (an integer and a real of the same value are equal; null
 * equals null), objects key by key whatever the order, arrays element by element. */
int gn_xj_same(const json_t *a, const json_t *b);

/* Decoders of a response object into the op's outputs; 0, or GN_EFORMAT with e naming
 * the missing or mistyped field. ax[] and monitor of readings are set to NaN (the
 * instrument fills them, not the driver). */
int gn_xj_get_real(const json_t *o, const char *key, double *v, gn_err *e);
int gn_xj_get_int(const json_t *o, const char *key, long long *v, gn_err *e);
int gn_xj_get_axis_status(const json_t *o, gn_axis_status *st, gn_err *e);
int gn_xj_get_source_status(const json_t *o, gn_source_status *st, gn_err *e);
int gn_xj_get_reading(const json_t *o, gn_reading *r, gn_err *e);
/* "readings" into buf: more than cap of them is GN_EFORMAT. */
int gn_xj_get_readings(const json_t *o, gn_reading *buf, size_t cap, size_t *n, gn_err *e);

#endif
