/* proto.h — the gonio control protocol (version 1.0, proto/PROTOCOL.md): JSON Lines over a
 * Unix (or 127.0.0.1 TCP) stream socket between goniod and its clients.
 *
 * Four parts, used by both ends:
 *   framing     gn_lineq: an incremental line framer for non-blocking sockets;
 *   messages    the class table, strict request validation, reply/event/banner builders and
 *               the encoder that turns a json_t into one "\n"-terminated line;
 *   time        the start_at format ("YYYY-MM-DDTHH:MM:SSZ") parsed and printed;
 *   client      gn_client: connect, check the banner, request/reply by id, queued events.
 * Every fallible function returns 0 (or a documented positive value) on success and a
 * negative GN_E* code on failure, with the message in the caller's gn_err. */
#ifndef GN_PROTO_H
#define GN_PROTO_H

#include "base.h"

#include <jansson.h>
#include <stddef.h>

#define GN_PROTO_MAJOR 1
#define GN_PROTO_MINOR 0
/* Longest line either side accepts, in bytes, not counting the "\n" or "\r\n". */
#define GN_PROTO_MAX_LINE (1024 * 1024)

/* ---------------------------------------------------------------------------------------
 * Framing */

/* An incremental line framer: feed it whatever recv() returned, pop whole lines.
 * The fields are private; the struct is public only so it can live inside another. */
typedef struct gn_lineq {
    char *rec;       /* queued records: [size_t len][bytes]['\0'], len SIZE_MAX = too long */
    size_t rec_len;  /* bytes used in rec */
    size_t rec_cap;  /* bytes allocated for rec */
    size_t rec_pos;  /* next record to pop */
    char *tail;      /* the incomplete last line */
    size_t tail_len; /* bytes in tail */
    size_t tail_cap; /* bytes allocated for tail (grows to max + 1) */
    size_t max;      /* longest line accepted, terminator excluded */
    int discarding;  /* 1 while dropping the rest of an over-long line */
} gn_lineq;

/* Prepare q for lines of at most max bytes (terminator excluded; 0 means
 * GN_PROTO_MAX_LINE). Allocates nothing yet; cannot fail. */
void gn_lineq_init(gn_lineq *q, size_t max);

/* Release q's memory; q may be re-initialised afterwards. */
void gn_lineq_free(gn_lineq *q);

/* Append n bytes received from the peer. Lines end at "\n"; a "\r" just before it is
 * removed; blank lines are skipped. A line that grows beyond max is cut off at once (memory
 * stays bounded by max plus the complete lines not yet popped): an error record takes its
 * place in the queue and the rest of it, up to and including the next "\n", is discarded,
 * so the connection recovers at the next line. Invalidates lines returned by earlier pops.
 * Returns 0, or GN_ENOMEM (q is unchanged then). */
int gn_lineq_feed(gn_lineq *q, const void *bytes, size_t n, gn_err *e);

/* Take the next complete line: returns 1 and sets *line (NUL-terminated, without its
 * terminator, valid until the next feed or pop) and *len; returns 0 when no complete line
 * is queued; returns GN_ERANGE once for each over-long line, in its place in the stream. */
int gn_lineq_pop(gn_lineq *q, const char **line, size_t *len, gn_err *e);

/* Bytes of an incomplete line held back (0 when the stream ends cleanly between lines;
 * a discarded over-long line counts as 1 until its "\n" arrives). */
size_t gn_lineq_pending(const gn_lineq *q);

/* ---------------------------------------------------------------------------------------
 * Message classes */

enum gn_proto_class {
    GN_PROTO_UNKNOWN = 0, /* a class this build does not know (allowed for replies/events) */
    /* banner */
    GN_PROTO_VERSION,
    /* requests (STATUS and RUNS are also the names of their replies) */
    GN_PROTO_STATUS,
    GN_PROTO_SUBMIT,
    GN_PROTO_PAUSE,
    GN_PROTO_RESUME,
    GN_PROTO_ABORT,
    GN_PROTO_RUNS,
    GN_PROTO_WATCH,
    /* replies */
    GN_PROTO_SUBMITTED,
    GN_PROTO_OK,
    GN_PROTO_ERROR,
    /* events (no id; only after WATCH) */
    GN_PROTO_STATE,
    GN_PROTO_PROGRESS,
    GN_PROTO_EVENT,
    GN_PROTO_NCLASSES
};

/* The wire name of cls ("STATUS"), or NULL for GN_PROTO_UNKNOWN and out-of-range values. */
const char *gn_proto_class_name(int cls);

/* The class named name, or GN_PROTO_UNKNOWN. Case-sensitive. */
int gn_proto_class_lookup(const char *name);

/* 1 if a client may send cls as a request. */
int gn_proto_class_is_request(int cls);

/* The "class" string of a message, or NULL if msg is not an object with a string class. */
const char *gn_proto_class_of(const json_t *msg);

/* ---------------------------------------------------------------------------------------
 * Validation */

/* Parse and strictly validate one request line (as popped from a gn_lineq). Checks, in
 * order: JSON syntax (duplicate keys rejected, position as line/column), an object, a
 * string "class" naming a request, an integer "id" >= 0, then the class's own fields (no
 * unknown keys, exact types). Messages name the JSON path: `$.mode: expected "deferred" or
 * "immediate"`. On success *msg holds the request with defaults filled in (PAUSE.mode =
 * "deferred", WATCH.enable = true), *cls its class and *id its id; the caller owns *msg.
 * On failure *msg is NULL and *id is the request's id if it had a valid one, else -1 — echo
 * it in the ERROR reply (omit the id when -1). Returns 0 or GN_EFORMAT (GN_ENOMEM). */
int gn_proto_parse_request(const char *line, size_t len, json_t **msg, int *cls, long long *id,
                           gn_err *e);

/* Parse a line a daemon sent (banner, reply or event): JSON syntax, an object, a string
 * "class" (any name: *cls is GN_PROTO_UNKNOWN for one this build does not know), and an
 * "id" that, if present, is an integer >= 0 (*id = -1 when absent). Data fields are not
 * checked. Returns 0 or GN_EFORMAT (GN_ENOMEM); the caller owns *msg. */
int gn_proto_parse_message(const char *line, size_t len, json_t **msg, int *cls, long long *id,
                           gn_err *e);

/* ---------------------------------------------------------------------------------------
 * Builders. Each returns a new object the caller owns (or NULL when out of memory, which
 * gn_proto_encode reports), with "class" as its first key. Add data fields with
 * json_object_set_new; never add null — leave the field out. */

/* {"class":cls} — a request; gn_client_request adds the id. */
json_t *gn_proto_request(const char *cls);

/* {"class":cls,"id":id}; id < 0 leaves the id out. */
json_t *gn_proto_reply(const char *cls, long long id);

/* {"class":"ERROR","id":id,"message":"..."}; id < 0 leaves the id out. */
json_t *gn_proto_error(long long id, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The banner: {"class":"VERSION","release":release,"proto_major":1,"proto_minor":0}. */
json_t *gn_proto_banner(const char *release);

/* {"class":cls} — an event (no id). */
json_t *gn_proto_event(const char *cls);

/* {"class":"STATE","run":run,"from":from,"to":to,"reason":reason}; NULL reason left out. */
json_t *gn_proto_event_state(long long run, const char *from, const char *to, const char *reason);

/* {"class":"PROGRESS","run","step","steps","samples","eta_s"}; eta_s left out when it is
 * negative or not finite (unknown). */
json_t *gn_proto_event_progress(long long run, long long step, long long steps, long long samples,
                                double eta_s);

/* {"class":"EVENT","run":run,"kind":kind,"detail":detail}; NULL detail left out. */
json_t *gn_proto_event_event(long long run, const char *kind, const char *detail);

/* Encode msg as one compact line ending in "\n": *line is malloc'd and NUL-terminated,
 * *len counts the "\n". Fails (GN_EINVAL) if msg is NULL, not an object, has no string
 * "class" or holds a null anywhere (the path is named), and (GN_ERANGE) if the line without
 * its "\n" would exceed GN_PROTO_MAX_LINE. Does not take ownership of msg. */
int gn_proto_encode(const json_t *msg, char **line, size_t *len, gn_err *e);

/* ---------------------------------------------------------------------------------------
 * Time: start_at and the other timestamps are UTC "YYYY-MM-DDTHH:MM:SSZ" exactly. */

/* Parse s into seconds since 1970-01-01T00:00:00Z (proleptic Gregorian, no leap seconds;
 * years 0000–9999). Returns 0 or GN_EFORMAT. */
int gn_proto_parse_utc(const char *s, long long *epoch_s, gn_err *e);

/* Print epoch_s into buf (>= 21 bytes) as "YYYY-MM-DDTHH:MM:SSZ"; returns 0, or GN_ERANGE
 * if the year falls outside 0000–9999. */
int gn_proto_format_utc(long long epoch_s, char *buf, size_t n, gn_err *e);

/* ---------------------------------------------------------------------------------------
 * Client. One gn_client per connection, used from one thread at a time. Timeouts are in
 * seconds: 0 polls once, negative waits forever. Errors name the socket ("/run/gonio.sock:
 * no reply to STATUS within 5 s"). */

typedef struct gn_client gn_client;

/* Connect to the daemon's Unix socket at socket_path, read its banner and refuse a
 * different proto_major. Returns 0 and *c, or GN_EIO (cannot connect, timed out, closed),
 * GN_EFORMAT (not a gonio banner), GN_ESTATE (incompatible protocol), GN_EINVAL, GN_ENOMEM. */
int gn_client_connect(gn_client **c, const char *socket_path, double timeout_s, gn_err *e);

/* The same over TCP (the daemon's optional 127.0.0.1 listener). */
int gn_client_connect_tcp(gn_client **c, const char *host, int port, double timeout_s, gn_err *e);

/* The same on an already-connected stream socket fd (a socketpair, an inherited socket);
 * the client owns fd from here on, even on failure. name labels its errors. */
int gn_client_connect_fd(gn_client **c, int fd, const char *name, double timeout_s, gn_err *e);

/* Send req (stolen, freed in every case) with the next id and wait up to timeout_s for the
 * reply carrying that id. The request is validated like the daemon would first (a bad one
 * is never sent: GN_EFORMAT). Events arriving meanwhile are queued for next_event; replies
 * with other ids (late answers to timed-out requests) are dropped. Returns 0 and *reply
 * (owned by the caller) for a normal reply. An ERROR reply — or an ERROR without id, which
 * answers the one request in flight — returns GN_ESTATE with the daemon's message and
 * *reply = NULL. Also GN_EIO (timeout, connection closed, socket error), GN_ERANGE (a line
 * from the daemon over GN_PROTO_MAX_LINE; the connection stays usable), GN_EFORMAT (the
 * daemon sent something that is not a protocol message). */
int gn_client_request(gn_client *c, json_t *req, json_t **reply, double timeout_s, gn_err *e);

/* Next event (a message without id, e.g. STATE, PROGRESS, EVENT after WATCH): queued
 * ones first, else wait up to timeout_s. Returns 1 and *ev (owned by the caller), 0 when
 * none arrived in time (*ev = NULL), or a negative code as for gn_client_request; once the
 * daemon has closed the connection, the queued events are still returned first. */
int gn_client_next_event(gn_client *c, json_t **ev, double timeout_s, gn_err *e);

/* Events dropped because the queue (GN_CLIENT_MAX_EVENTS) was full: the oldest go first. */
#define GN_CLIENT_MAX_EVENTS 4096
long long gn_client_events_dropped(const gn_client *c);

/* The daemon's banner: its release string and its protocol minor version. */
const char *gn_client_release(const gn_client *c);
int gn_client_proto_minor(const gn_client *c);

/* The socket, for poll() in the caller's own loop. Events may already be queued (read
 * while a request waited): drain them with next_event(timeout 0) until it returns 0 before
 * polling; when the socket is readable, call next_event with timeout 0 again. */
int gn_client_fd(const gn_client *c);

/* Close the connection and free c (NULL is fine). */
void gn_client_close(gn_client *c);

#endif
