/* stage.h — what the stage runner (process.c) and its stages (stage_*.c) share, private
 * to post/. A stage is one table entry: a name, the hash of what it reads (its input
 * hash), the function that runs it and returns its artifact rows, optionally a hash of
 * the outputs it leaves in the database (checked before skipping it), and the one-line
 * key figure drawn from its rows' metrics. */
#ifndef GN_POST_STAGE_H
#define GN_POST_STAGE_H

#include "post.h"

#include <jansson.h>

/* One artifact row a stage made. The runner adds metrics.input_hash, metrics.part and
 * (for stages with an output hash) metrics.output_hash, and writes all rows in one
 * transaction. Files a row names are path and metrics.files[].path (absolute). */
typedef struct proc_row {
    const char *kind;
    char *path;    /* malloc'd or NULL */
    char *content; /* malloc'd or NULL */
    size_t content_len;
    json_t *metrics; /* owned (an object) */
} proc_row;

typedef struct proc_rows {
    proc_row v[16];
    int n;
} proc_rows;

/* Add a row; takes ownership of path, content and metrics (also on failure). */
int proc_rows_add(proc_rows *r, const char *kind, char *path, char *content, size_t len,
                  json_t *metrics, gn_err *e);

/* The latest artifacts of a stage (its rows of one execution), as loaded from the store. */
typedef struct proc_latest {
    int n;
    int64_t first, last;
    json_t *rows;  /* array of {"kind", "path", "metrics"} */
    char *content; /* of the first row that has some (NUL-terminated), or NULL */
    double wall_s;
    long peak_rss_kb;
} proc_latest;

typedef struct proc_ctx {
    gn_store *s;
    const char *db;
    int64_t run;
    gn_run_info ri;
    char *out_dir; /* absolute (4096 bytes); proc_out_dir makes it exist */
    int out_made;
    unsigned exports;
    const gn_scene *scene; /* NULL: no scene */
    unsigned components;   /* the components the tree stage writes: the scene's, or all (0xF) */
    double budget;         /* the tree's error budget: the scene's, or 0.05 */
    size_t tree_max_bytes; /* the RADIANCE export tree's cap: the scene's or the option's (0:
                              stage_export.c's default) */
    const char *stage; /* the stage now running */
    gn_process_progress_fn progress;
    void *progress_ctx;
    proc_latest done[GN_PROCESS_MAX_STAGES]; /* stages before the current one */
    const char *done_name[GN_PROCESS_MAX_STAGES];
    int ndone;
} proc_ctx;

/* The latest artifacts of an earlier stage of this invocation, or NULL. */
const proc_latest *proc_done(const proc_ctx *c, const char *stage);

/* A stage's input hash: 0 with *h set; GN_STAGE_NOT_NEEDED (a positive code) with a reason
 * in note when the run does not need the stage; or a GN_E* error. */
typedef int (*proc_hash_fn)(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e);
typedef int (*proc_run_fn)(proc_ctx *c, proc_rows *out, gn_err *e);
typedef int (*proc_out_fn)(proc_ctx *c, uint64_t *h, gn_err *e);
typedef void (*proc_figure_fn)(const json_t *metrics, char *buf, size_t n);

typedef struct proc_stage {
    const char *name;
    proc_hash_fn input_hash;
    proc_run_fn run;
    proc_out_fn output_hash; /* NULL: outputs are the files the rows name */
    proc_figure_fn figure;   /* metrics: the array of the rows' metrics objects */
} proc_stage;

/* The stages (stage_normalise.c, stage_fit.c, stage_export.c). */
int proc_normalise_hash(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e);
int proc_normalise_run(proc_ctx *c, proc_rows *out, gn_err *e);
int proc_normalise_output(proc_ctx *c, uint64_t *h, gn_err *e);
void proc_normalise_figure(const json_t *metrics, char *buf, size_t n);

int proc_fit_hash(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e);
int proc_fit_run(proc_ctx *c, proc_rows *out, gn_err *e);
void proc_fit_figure(const json_t *metrics, char *buf, size_t n);

int proc_export_hash(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e);
int proc_export_run(proc_ctx *c, proc_rows *out, gn_err *e);
void proc_export_figure(const json_t *metrics, char *buf, size_t n);

int proc_interp_hash(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e);
int proc_interp_run(proc_ctx *c, proc_rows *out, gn_err *e);
void proc_interp_figure(const json_t *metrics, char *buf, size_t n);

int proc_ttree_hash(proc_ctx *c, uint64_t *h, char *note, size_t nnote, gn_err *e);
int proc_ttree_run(proc_ctx *c, proc_rows *out, gn_err *e);
void proc_ttree_figure(const json_t *metrics, char *buf, size_t n);

/* The run's normalised samples as the interp and ttree stages score them: flagged samples
 * left out, 8-neighbour weights, 10 % held out with seed 1 (stage_interp.c). */
int proc_load_heldout(proc_ctx *c, gn_fit_data *d, gn_err *e);

/* The streams gn_fit_data_load_store reads (fit/data_store.c): normalised primary streams
 * with a hemisphere. */
int proc_is_fittable(const gn_stream_info *si);

/* Hash the streams of a run that pass `keep` (id, kind, direction, hemisphere, quantity,
 * source, sample count, highest sample id); *n gets how many passed. */
int proc_hash_streams(proc_ctx *c, gn_hash *h, int (*keep)(const gn_stream_info *si), int *n,
                      gn_err *e);

/* The components run c->run measured (bits gn_part), from its primary streams with a
 * hemisphere and samples: θi > 90° is light on the back side (stage_scene.c). */
int proc_measured_parts(proc_ctx *c, unsigned *parts, gn_err *e);

/* After a chain run for a scene: remove the run's artifact rows of the stages st[0..nst)
 * other than the latest execution of those that ran or were unchanged, and the files they
 * name inside c->out_dir that no remaining row names; *removed counts the rows. */
int proc_scene_prune(proc_ctx *c, const gn_stage_report *st, int nst, int64_t *removed,
                     gn_err *e);

/* Create the output directory (mkdir -p) before the first file is written, and make
 * c->out_dir its real path. */
int proc_out_dir(proc_ctx *c, gn_err *e);

/* Size of a file in bytes, -1 if it does not exist. */
long long proc_file_size(const char *path);

/* {"path": path, "bytes": size} appended to array files. */
void proc_files_add(json_t *files, const char *path);

#endif
