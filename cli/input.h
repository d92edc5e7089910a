/* input.h — private to cli/: the inputs and figures shared by `gonio interp`, `ttree` and
 * `klems` (input.c). */
#ifndef GN_CLI_INPUT_H
#define GN_CLI_INPUT_H

#include "cli.h"
#include "post.h"

#include <jansson.h>

double cli_wall(void);       /* monotonic seconds */
long cli_peak_rss_kb(void);  /* getrusage ru_maxrss */

/* A number option in [lo, hi] (NULL: unchanged); 0 ok, −1 bad. */
int cli_num(const char *s, double lo, double hi, double *v);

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
#define cli_errors_json(src, parts, d, truth, rev) ((json_t *)gn_errors_json(src, parts, d, truth, rev))

/* One line per side and set of cli_errors_json's object. */
void cli_errors_print(const json_t *errs);

#endif
