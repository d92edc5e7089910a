/* input.h — private to cli/: the inputs and figures shared by `gonio interp`, `ttree` and
 * `klems` (input.c). */
#ifndef GN_CLI_INPUT_H
#define GN_CLI_INPUT_H

#include "cli.h"
#include "post.h"

#include <jansson.h>

double cli_wall(void);      /* monotonic seconds */
long cli_peak_rss_kb(void); /* getrusage ru_maxrss */

/* A number option in [lo, hi] (NULL: unchanged); 0 ok, −1 bad. */
int cli_num(const char *s, double lo, double hi, double *v);

/* The value s of option --opt (NULL: not given, *v unchanged) as a number in [lo, hi],
 * a whole one when whole; 0 ok, −1 with one line naming the option, the value and the
 * range in msg. */
int cli_opt_num(const char *opt, const char *s, double lo, double hi, int whole, double *v,
                char *msg, size_t n);

/* 0 when an output file can be created at out (its folder exists and is writable, out is
 * not a folder); else a GN_E code with "OUT: cannot create: reason" in e. Checked before
 * the work, so a typo in -o does not cost a build. */
int cli_out_ok(const char *out, gn_err *e);

/* −1 with one line in msg when a file of files[0..n) is named twice (naming it and both
 * argument numbers: its samples would count double), or when out is one of them or truth
 * (NULL: none; the run would replace what it reads); "the same" is the same text or
 * another path to the same file. 0 otherwise. */
int cli_files_ok(const char *out, const char *const *files, int n, const char *truth, char *msg,
                 size_t len);

/* Samples of --db/--run and/or Mountain files, solid-angle weights (8 neighbours), a
 * deterministic fraction held out. */
int cli_load_data(const char *db, long long run, const char *const *files, int nfiles,
                  double holdout, gn_fit_data *d, gn_err *e);

/* 1 when path looks like a stored representation (fit JSON, XML, interpolant), 0 when it
 * looks like a Mountain text file. */
int cli_is_repr(const char *path);

/* Progress to stderr (ctx: the command name) when stderr is a terminal and not quiet. */
gn_interp_progress_fn cli_progress(int quiet);

/* gn_errors_json (post.h) as a json_t. */
#define cli_errors_json(src, parts, d, truth, rev)                                                 \
    ((json_t *)gn_errors_json(src, parts, d, truth, rev))

/* One line per side and set of cli_errors_json's object. */
void cli_errors_print(const json_t *errs);

#endif
