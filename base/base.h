/* base.h — the conventions every gonio module shares: error codes, the caller-owned
 * error context (gn_err) that names the place a failure happened, and the logging macros.
 * No globals: every function that can fail takes a gn_err * and returns 0 or a GN_E* code. */
#ifndef GN_BASE_H
#define GN_BASE_H

#include <stddef.h>
#include <stdio.h>

/* Return codes: 0 is success, failures are negative. */
enum {
    GN_OK = 0,
    GN_EINVAL = -1,    /* bad argument or malformed input */
    GN_ENOMEM = -2,    /* allocation failed */
    GN_EIO = -3,       /* read/write/OS failure */
    GN_EFORMAT = -4,   /* input file or message does not follow its format */
    GN_ERANGE = -5,    /* a value outside its allowed range */
    GN_ENOTFOUND = -6, /* named thing (run, file, key) does not exist */
    GN_EDB = -7,       /* the session database refused */
    GN_ESTATE = -8,    /* operation not allowed in the current state */
    GN_ECANCELED = -9, /* interrupted on request (pause, abort) */
    GN_EBUSY = -10,    /* a resource is held elsewhere for now: try again later */
    GN_ESOURCE = -11,  /* the light source failed (seen from the beam path or warm-up) */
};

#define GN_ERR_MSG_MAX 512

/* Error context owned by the caller. The first failure wins: later gn_err_set calls
 * on an already-set context are ignored, so the innermost, most precise message stays. */
typedef struct gn_err {
    int code;
    char msg[GN_ERR_MSG_MAX];
    /* The device whose operation failed, when the failure came through a device wrapper
     * (drivers.h), else empty: the sequencer classifies faults by it and by code, never
     * by the message text. */
    char device[48];
} gn_err;

/* Clear an error context before reuse. */
void gn_err_clear(gn_err *e);

/* Record a failure (printf-style message naming file:line, field or device) and return
 * code, so callers can write `return gn_err_set(e, GN_EINVAL, "...")`. e may be NULL. */
int gn_err_set(gn_err *e, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* Short name of a GN_E* code ("invalid", "format", ...). */
const char *gn_strerror(int code);

/* Logging: stderr lines with a syslog priority prefix "<N>" that journald understands,
 * then the per-file prefix. Define GN_LOG_PREFIX before including to name the file. */
#ifndef GN_LOG_PREFIX
#define GN_LOG_PREFIX "gonio"
#endif
void gn_log(int prio, const char *prefix, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
#define GN_LOG_ERR(...) gn_log(3, GN_LOG_PREFIX, __VA_ARGS__)
#define GN_LOG_WARN(...) gn_log(4, GN_LOG_PREFIX, __VA_ARGS__)
#define GN_LOG_INFO(...) gn_log(6, GN_LOG_PREFIX, __VA_ARGS__)
#define GN_LOG_DEBUG(...) gn_log(7, GN_LOG_PREFIX, __VA_ARGS__)

/* Format a double with the fewest significant digits (≤ 17) that parse back to exactly
 * the same value; writes into buf (≥ 32 bytes) and returns buf. */
char *gn_fmt_double(char *buf, size_t n, double v);

/* ---- files a user names (file.c) ---- */

/* Open path for reading if it is a regular file. NULL with "path: not a regular file (a
 * character device)" or "path: cannot open: ..." in e otherwise; never blocks on a FIFO. */
FILE *gn_fopen_regular(const char *path, gn_err *e);

/* ---- output files written whole or not at all (outfile.c) ---- */

/* Start writing path: the name to write to (malloc'd; NULL with e set when it cannot be
 * made). A new empty file beside path (path.tmp-XXXXXX, created exclusively, with the
 * permission bits of the file it replaces), or path itself when path exists and is not a
 * regular file, or is a dangling link. A link to a file: the new file goes beside the file
 * it names. */
char *gn_out_begin(const char *path, gn_err *e);

/* Finish gn_out_begin's file (frees tmp): when ok, rename it over its destination, else
 * remove it; an older file is left as it was unless the rename succeeds. 0, or the error
 * ("path: cannot replace: reason") in e. */
int gn_out_commit(char *tmp, const char *path, int ok, gn_err *e);

/* ---- text from outside (text.c) ---- */

/* Offset of the first byte of s[0..n) that does not start a valid UTF-8 sequence (RFC
 * 3629: overlong forms, surrogates and code points above U+10FFFF are invalid), or -1
 * when all of it is valid. */
long gn_utf8_invalid_at(const char *s, size_t n);

/* Offset of the first control character in s[0..n) (C0, DEL, or C1 U+0080–U+009F; tab
 * and newline count), or -1. Invalid UTF-8 bytes are skipped, not reported. */
long gn_text_control_at(const char *s, size_t n);

enum {
    GN_TEXT_JSON = 0,     /* invalid UTF-8 bytes become U+FFFD; controls stay (JSON escapes them) */
    GN_TEXT_TERMINAL = 1, /* invalid bytes and control characters become "\xNN" */
};

/* A malloc'd copy of the NUL-terminated s (NULL: "") that is valid UTF-8 and, for
 * GN_TEXT_TERMINAL, free of control characters; NULL only when out of memory. */
char *gn_text_clean(const char *s, int mode);

/* The injectable clock (DESIGN.md §2): every module takes time from a gn_clock, never
 * from the OS. The wall clock is CLOCK_MONOTONIC for the real instrument; the virtual
 * clock only moves when someone sleeps on it, so a simulated 48-hour plan runs as fast
 * as the code can compute it. */
typedef struct gn_clock gn_clock;

/* A monotonic wall clock; now() starts at 0 when created. */
gn_clock *gn_clock_wall_new(void);

/* The same, with now() starting at t0 (a run clock that carries on after a restart). */
gn_clock *gn_clock_wall_at(double t0);

/* A wall clock that runs `speed` times faster than CLOCK_MONOTONIC (now() starts at t0,
 * sleeping waits the scaled real time): a wire-level simulator and goniod on real
 * drivers both on it run a plan `speed` times faster while their real timeouts still
 * hold. speed <= 0 is 1. */
gn_clock *gn_clock_wall_scaled_new(double t0, double speed);

/* A virtual clock starting at t0 seconds. */
gn_clock *gn_clock_virtual_new(double t0);

/* A virtual clock that runs at most `speed` simulated seconds per wall second: sleeping
 * also waits (t − now)/speed of wall time. Lets tests watch, pause and kill a simulated
 * run mid-way. speed <= 0 behaves like gn_clock_virtual_new. */
gn_clock *gn_clock_paced_new(double t0, double speed);

void gn_clock_free(gn_clock *c);

/* Seconds since the clock's origin. */
double gn_clock_now(gn_clock *c);

/* Block until now() >= t (wall), or jump now() to t if it is later (virtual). */
void gn_clock_sleep_until(gn_clock *c, double t);

/* 1 for a virtual clock. */
int gn_clock_is_virtual(const gn_clock *c);

#endif
