/* proto_int.h — helpers shared by the proto/ files and nobody else: naming JSON values
 * and paths in error messages, the per-class field check, and the client's internals. */
#ifndef GN_PROTO_INT_H
#define GN_PROTO_INT_H

#include "proto.h"

/* Longest key or string value quoted in an error message before it is cut with "...". */
#define GN_PROTO_QUOTE_MAX 64

/* Write s into buf as a JSON string literal, escaped and cut to GN_PROTO_QUOTE_MAX
 * characters ("\"FOO\""); returns buf. */
char *gn_proto_quote(char *buf, size_t n, const char *s);

/* Write the path of key under the top-level object: "$.mode", or "$[\"a b\"]" when the key
 * is not a plain identifier; returns buf. */
char *gn_proto_key_path(char *buf, size_t n, const char *key);

/* "an object", "a string", "null", ... for "expected X, got Y" messages. */
const char *gn_proto_type_name(const json_t *v);

/* Check the data fields of a request whose envelope (class, id) is already valid: no
 * unknown keys, exact types, required fields present; fill in defaults. GN_EFORMAT with
 * the JSON path, or GN_ENOMEM. */
int gn_proto_check_fields(json_t *msg, int cls, gn_err *e);

/* ---- client internals (client.c, client_io.c, client_connect.c) ---- */

#define GN_CLIENT_RECV_CHUNK 65536

struct gn_client {
    int fd;
    char *name;        /* socket path or host:port, prefix of every error */
    gn_clock *clock;   /* wall clock for the deadlines */
    gn_lineq q;        /* bytes received, framed */
    long long next_id; /* id of the next request */
    json_t **ev;       /* ring of GN_CLIENT_MAX_EVENTS queued events */
    size_t ev_head, ev_count;
    long long dropped; /* events lost to a full ring */
    int eof;           /* the daemon closed its end */
    int eof_partial;   /* ... in the middle of a line */
    char *release;     /* from the banner */
    int proto_minor;
    char rbuf[GN_CLIENT_RECV_CHUNK];
};

/* The deadline timeout_s from now (INFINITY when timeout_s < 0). */
double gn_client_deadline(gn_client *c, double timeout_s);

/* Wrap a connected socket: take fd and clk (both freed on failure), read and check the
 * banner before deadline. */
int gn_client_start(gn_client **out, int fd, const char *name, gn_clock *clk, double deadline,
                    gn_err *e);

/* Send all n bytes before deadline, reading whatever arrives meanwhile into c->q so
 * neither side can block the other. 0, or GN_EIO (timeout, closed, socket error). */
int gn_client_send(gn_client *c, const char *buf, size_t n, double deadline, gn_err *e);

/* The next message from the daemon before deadline: 1 with *msg (caller owns), *cls, *id
 * (-1 when absent); 0 on timeout; GN_EIO when closed or on a socket error, GN_ERANGE for an
 * over-long line, GN_EFORMAT for a line that is not a protocol message. */
int gn_client_read(gn_client *c, double deadline, json_t **msg, int *cls, long long *id, gn_err *e);

#endif
