/* pab_internal.h — what the pabopto files share but callers never see: the bounded
 * line reader, the exact number parser, and the header-line interpreter. Names carry the
 * gn_pab_ prefix because they cross files; nothing here is part of the public API
 * (tests include it to check the number parser against strtod). */
#ifndef GN_PAB_INTERNAL_H
#define GN_PAB_INTERNAL_H

#include "pabopto.h"

#include <stddef.h>
#include <stdio.h>

/* Longest line accepted (header or data), in bytes without the newline. */
#define GN_PAB_LINE_MAX ((size_t)1 << 20)

/* ---- lines.c: buffered line reader with a hard line-length cap ---- */

typedef struct gn_pab_lines {
    FILE *fp;
    char *buf;
    size_t cap;        /* bytes allocated */
    size_t start, end; /* unread bytes are buf[start, end) */
    size_t max;        /* longest line accepted */
    int eof;
    int long_has_cr; /* set with GN_ERANGE: the over-long line holds a '\r' */
} gn_pab_lines;

/* Prepare to read fp with an initial buffer of `initial` bytes. GN_ENOMEM on failure. */
int gn_pab_lines_init(gn_pab_lines *l, FILE *fp, size_t initial, size_t max);

/* Next line without its '\n' (a trailing '\r' is kept), NUL-terminated, writable and valid
 * until the next call. Returns 1 with a line, 0 at end of input, GN_EIO on a read error
 * (errno kept), GN_ERANGE when the line is longer than l->max, GN_ENOMEM. */
int gn_pab_lines_next(gn_pab_lines *l, char **line, size_t *len);

void gn_pab_lines_free(gn_pab_lines *l);

/* ---- number.c: text to double, bit-identical to strtod ---- */

enum {
    GN_PAB_NUM_OK = 0,
    GN_PAB_NUM_TEXT = 1,      /* not (entirely) a number */
    GN_PAB_NUM_NONFINITE = 2, /* nan, inf, or a value that overflows to ±inf */
    GN_PAB_NUM_HEX = 3,       /* hexadecimal (0x1e, 0x1p3): strtod reads it, this format not */
};

/* The field starting at p runs to the first space, tab or lim (exclusive); *tok_end is set
 * to that point. Parses the whole field into *out, giving exactly the double strtod gives
 * (C locale), except that hexadecimal is refused. p[0] must not be a separator and p < lim; *lim must be writable (it is
 * borrowed for a NUL terminator and restored). Returns a GN_PAB_NUM_* code. */
int gn_pab_number(char *p, char *lim, double *out, char **tok_end);

/* ---- header.c: interpreting '#' lines ---- */

/* Header parse state beyond gn_pab_header: which keys were seen and where. */
typedef struct gn_pab_hstate {
    long format_line; /* line of the last #format:, 0 if none */
    long theta_line;  /* line that set theta_i, 0 if none */
    long phi_line;    /* line that set phi_i, 0 if none */
    long datapoints_line; /* line of the last #datapoints_in_file, 0 if none */
    /* The incident direction as each way of giving it said it, to refuse a conflict. */
    long intheta_line, inphi_line, incident_line; /* 0: not given */
    double intheta, inphi, incident[2];
    size_t keys_cap;
} gn_pab_hstate;

/* Interpret one header line (line[0] == '#', no newline, '\r' stripped, len bytes) at
 * line number lineno: append it to h->keys and apply the keys RADIANCE reads. On a
 * malformed key writes "name:lineno: ..." into msg (msgsz bytes) and returns GN_EFORMAT;
 * GN_ENOMEM if allocation fails. */
int gn_pab_header_line(gn_pab_header *h, gn_pab_hstate *st, char *line, size_t len,
                       const char *name, long lineno, char *msg, size_t msgsz);

#endif
