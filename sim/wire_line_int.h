/* wire_line_int.h — private to sim/wire_line*.c: the state of one line-protocol
 * instrument (what it remembers between commands) and the command handler that answers
 * a line from the hub's sim device. The server (wire_line.c) owns sockets, framing and
 * faults; the handler (wire_line_cmd.c) owns the command sets. */
#ifndef GN_WIRE_LINE_INT_H
#define GN_WIRE_LINE_INT_H

#include "sim.h"

enum { GN_WL_SCPI = 0, GN_WL_SHUTTER, GN_WL_SR830 };

#define GN_WL_ERRQ 16      /* SCPI error queue depth */
#define GN_WL_BUFPTS 16383 /* SR830 buffer points (then it stops filling) */
#define GN_WL_TRCA_MAX 512 /* values per TRCA? reply */
#define GN_WL_REPLY 16384  /* reply bytes */

typedef struct gn_wl_state {
    int proto;
    gn_wire *w;
    char device[48];
    /* scpi-lamp */
    int errq[GN_WL_ERRQ], nerr;
    double curr_set; /* A, the last accepted CURR */
    /* shutter */
    char sh_err[128];
    /* sr830 */
    int sens, oflt, srat, overload, streaming;
    double *pts;
    size_t npts;
} gn_wl_state;

/* Protocol name → GN_WL_*, or -1. */
int gn_wl_proto(const char *name);
/* Initialise for protocol p in front of device (checked to exist with a matching class:
 * scpi-lamp a source, shutter a shutter, sr830 a detector or monitor). */
int gn_wl_state_init(gn_wl_state *st, gn_wire *w, const char *device, int proto, gn_err *e);
void gn_wl_state_free(gn_wl_state *st);
/* Answer one command line (no terminator): the reply text into out (cap ≥ GN_WL_REPLY)
 * and *has_reply 1, or *has_reply 0 for a setting that answers nothing. */
void gn_wl_handle(gn_wl_state *st, const char *line, char *out, size_t cap, int *has_reply);

#endif
