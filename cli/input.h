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

/* {"n", "rel_rms", "log_rms"[, reversed figures and the reciprocity gap]}. */
json_t *cli_herr_json(const gn_herr2 *h, int reverse);

/* Errors of src (pab-opto frame) per side it holds: on the held-out samples of d (may be
 * NULL) and at truth (may be NULL); reflection in both argument orders, transmission too
 * when reverse_t. */
json_t *cli_errors_json(const gn_bsdf_src *src, unsigned parts, const gn_fit_data *d,
                        const gn_truth *truth, int reverse_t);

/* One line per side and set of cli_errors_json's object. */
void cli_errors_print(const json_t *errs);

#endif
