/* pabopto.h — reader and writer for pab-opto "Mountain" text files (pgII exports and the
 * files RADIANCE's pabopto2bsdf reads; see ../shared/notes/pgii.md §9–§10).
 *
 * A file is a header of '#' lines (key, then TAB or spaces, then value), then data lines
 * "θo φo value" (or three values for CIE-XYZ). The reader streams: the header is parsed
 * by gn_pab_open, samples come one at a time from gn_pab_next, so memory stays bounded
 * whatever the file size. Every header line is kept, in order, including keys this code
 * does not understand, so a run stores what the instrument wrote. */
#ifndef GN_PABOPTO_H
#define GN_PABOPTO_H

#include "base.h"

#include <stdio.h>

/* What the values are (#format: theta phi <QUANTITY>). RAW is a detector reading
 * (e.g. "[uA]"): not normalised, not accepted by RADIANCE. */
typedef enum {
    GN_PAB_BSDF = 0,
    GN_PAB_DSF,
    GN_PAB_BRDF,
    GN_PAB_BTDF,
    GN_PAB_RAW,
} gn_pab_quantity;

/* One header line, "#key<sep>value". key excludes the '#' but keeps a trailing ':'
 * when the file has one ("format:", "colorimetry:"); value is the rest of the line
 * with leading separators removed, verbatim (quotes kept). */
typedef struct gn_pab_key {
    char *key;
    char *value;
} gn_pab_key;

typedef struct gn_pab_header {
    gn_pab_key *keys; /* every header line, file order */
    size_t nkeys;
    char *sample_name;     /* #sample_name without quotes, or NULL */
    char *sample_label;    /* #sample_label without quotes, or NULL */
    gn_pab_quantity quantity;
    char *unit;            /* RAW: the unit text as written, e.g. "[uA]"; else NULL */
    int channels;          /* 1 (CIE-Y or none) or 3 (#colorimetry: CIE-XYZ) */
    double theta_i, phi_i; /* incident direction, degrees (pab-opto convention) */
    double upphi;          /* #upphi, default 0 */
    long datapoints;       /* #datapoints_in_file, or -1 when absent */
    int normalised;        /* 1 unless quantity == GN_PAB_RAW */
} gn_pab_header;

/* One data line. v[1], v[2] are only meaningful when channels == 3. */
typedef struct gn_pab_sample {
    double theta, phi;
    double v[3];
    long line; /* 1-based line number in the file */
} gn_pab_sample;

typedef struct gn_pab_reader gn_pab_reader;

/* Open path and parse its header. Fails (GN_EIO, GN_EFORMAT) with "path:line: what was
 * expected" in e: missing #format:, missing incident direction, bad numbers in keys RADIANCE
 * reads, θi outside 0–180, an empty file, a header with no data line after it. On success
 * *out must be closed with gn_pab_close. */
int gn_pab_open(gn_pab_reader **out, const char *path, gn_err *e);

/* Same on an already open stream; name is used in messages. The stream is not closed. */
int gn_pab_open_fp(gn_pab_reader **out, FILE *fp, const char *name, gn_err *e);

const gn_pab_header *gn_pab_header_get(const gn_pab_reader *r);

/* Read the next data line into *s. Returns 1 with a sample, 0 at end of file, or a
 * negative GN_E* code with "path:line: ..." in e for: wrong number of fields, text in a
 * number, NaN/Inf, θ outside 0–180, φ not finite, a '#' header line after data, output
 * on both sides of the sample (front θ ≤ 90 and back θ > 90) in one file. Blank lines
 * are skipped. After an error the reader only returns that error again. */
int gn_pab_next(gn_pab_reader *r, gn_pab_sample *s, gn_err *e);

/* 'r' (reflection: output on the incident side), 't' (transmission), or 0 before the
 * first sample has been read. */
int gn_pab_hemisphere(const gn_pab_reader *r);

/* Free the reader (and close the file if gn_pab_open opened it). NULL is fine. */
void gn_pab_close(gn_pab_reader *r);

/* Quantity name as written after "#format: theta phi" (BSDF, DSF, BRDF, BTDF). */
const char *gn_pab_quantity_name(gn_pab_quantity q);

typedef struct gn_pab_writer gn_pab_writer;

/* Create path and write the header: each of keys[0..nkeys) as "#key\tvalue" in order.
 * The caller supplies the keys RADIANCE needs (#sample_name, #format:, #intheta/#inphi
 * or #incident_angle, #upphi, #colorimetry:); the writer adds none of its own. */
int gn_pab_writer_open(gn_pab_writer **out, const char *path, const gn_pab_key *keys,
                       size_t nkeys, int channels, gn_err *e);

/* Write one data line "θ<TAB>φ<TAB>v[0]..." with shortest round-trip formatting, so a
 * re-import reproduces every double exactly. */
int gn_pab_writer_put(gn_pab_writer *w, const gn_pab_sample *s, gn_err *e);

/* Flush, close, and free. Returns the first write error, if any. NULL is fine. */
int gn_pab_writer_close(gn_pab_writer *w, gn_err *e);

/* Free a header's owned strings and key array (for headers the caller built). */
void gn_pab_header_free(gn_pab_header *h);

#endif
