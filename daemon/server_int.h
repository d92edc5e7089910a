/* server_int.h — what the control server's files (server*.c) share and nobody else uses:
 * the server and per-client structs, the listeners, client I/O with its bounded output
 * queue, and the request handler. The public API is the "control server" section of
 * daemon.h. Everything here runs on the one thread that calls gn_server_poll. */
#ifndef GN_SERVER_INT_H
#define GN_SERVER_INT_H

#include "daemon.h"
#include "proto.h"

#include <poll.h>
#include <sys/types.h>

#define GN_SRV_RECV_CHUNK 65536 /* bytes per recv() */
#define GN_SRV_RECV_ROUNDS 4    /* recv() calls per client per iteration (fairness) */
#define GN_SRV_ACCEPT_BATCH 64  /* accept() calls per listener per iteration */
#define GN_SRV_EVENT_BATCH 4096 /* core events drained per iteration ... */
#define GN_SRV_EVENT_BYTES (256 * 1024) /* ... and encoded bytes: flush between bursts */

/* One connection. Input is framed by a gn_lineq; output is a byte queue bounded by the
 * server's queue_bytes: appending beyond it drops the client. */
typedef struct gn_srv_client {
    int fd;
    unsigned long long serial; /* unique for the server's life: a reply owed survives a
                                  reconnect on the same fd number */
    char name[64];  /* "unix#7", "127.0.0.1:40122#8": for the log */
    gn_lineq in;
    char *out;      /* queued output bytes out[out_pos..out_len) */
    size_t out_pos, out_len, out_cap;
    int watch;      /* events are delivered */
    int errors;     /* consecutive protocol errors */
    int closing;    /* read no more; close once the output is flushed */
    int dead;       /* close at the end of this iteration */
} gn_srv_client;

struct gn_server {
    gn_core *core;
    int unix_fd, tcp_fd;   /* listeners, -1 when absent */
    int tcp_port;          /* bound TCP port, 0 when none */
    char *path;            /* Unix socket path (unlinked on close), NULL when none */
    dev_t sock_dev;        /* identity of the socket file we created */
    ino_t sock_ino;
    size_t max_clients, queue_bytes;
    char *banner;          /* the encoded VERSION line */
    size_t banner_len;
    gn_srv_client **cl;    /* connected clients */
    size_t ncl;
    struct pollfd *pfd;    /* poll set, rebuilt every iteration */
    size_t pfd_cap;
    int events_pending;    /* the last drain stopped at the batch limit */
    unsigned long long next_serial;
    /* the SUBMIT being compiled by the core: who asked, with which id */
    int submit_pending;
    unsigned long long submit_client;
    long long submit_id;
    char rbuf[GN_SRV_RECV_CHUNK];
};

/* ---- listeners (server_listen.c) ---- */

/* Create, bind (mode 0660) and listen on the Unix socket path. A socket file nobody
 * listens on is replaced; a live one is refused (GN_ESTATE); anything that is not a
 * socket is left alone (GN_EIO). Creates a missing parent directory (mode 0750).
 * Returns the listening fd (non-blocking, close-on-exec) or a negative GN_E* code;
 * dev and ino identify the socket file so close can unlink only its own. */
int gn_srv_listen_unix(const char *path, dev_t *dev, ino_t *ino, gn_err *e);

/* Listen on 127.0.0.1:port (port < 0: any free port). Returns the fd and *bound, or a
 * negative GN_E* code. */
int gn_srv_listen_tcp(int port, int *bound, gn_err *e);

/* ---- client I/O (server_client.c) ---- */

/* A new client on the connected socket fd (made non-blocking here) with the banner
 * queued; NULL (fd closed) when out of memory. */
gn_srv_client *gn_srv_client_new(gn_server *s, int fd, const char *peer);
void gn_srv_client_free(gn_srv_client *c);

/* Queue n bytes for c. A client whose queue would exceed the server's queue_bytes is
 * marked dead (a lone message into an empty queue is always accepted). 0, or -1 when c is
 * (now) dead. */
int gn_srv_client_queue(gn_server *s, gn_srv_client *c, const char *buf, size_t n);

/* Encode msg (stolen) and queue it for c. A message that cannot be encoded is logged and
 * replaced by an ERROR carrying id (when id >= 0). 0, or -1 when c is dead. */
int gn_srv_client_send(gn_server *s, gn_srv_client *c, json_t *msg, long long id);

/* Read what c sent (a bounded amount per call) and handle every complete line. EOF
 * closes c once its output is flushed; socket errors mark it dead. */
void gn_srv_client_read(gn_server *s, gn_srv_client *c);

/* Send as much queued output as the socket takes without blocking. */
void gn_srv_client_flush(gn_srv_client *c);

/* ---- requests (server_req.c) ---- */

/* Answer one line from c: exactly one reply, ERROR for anything malformed. After
 * GN_SERVER_MAX_ERRORS consecutive protocol errors c is told so and closed. */
void gn_srv_handle_line(gn_server *s, gn_srv_client *c, const char *line, size_t len);

/* The SUBMIT the core finished compiling, if any: the reply goes to the client that sent
 * it, if it is still connected. Called every iteration of the loop. */
void gn_srv_submit_done(gn_server *s);

/* Answer a line that exceeded GN_PROTO_MAX_LINE (an ERROR without id). */
void gn_srv_handle_overlong(gn_server *s, gn_srv_client *c);

/* ---- STATUS (server_status.c) ---- */

/* The STATUS reply to request id: every field of the core's status that is known (NAN
 * and empty ones left out, never null). NULL when out of memory. */
json_t *gn_srv_status_reply(gn_core *core, long long id);

#endif
