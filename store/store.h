/* store.h — the session database (DESIGN.md §5): one SQLite file per session holding
 * runs, their streams (primary, dark, reference, monitor, beam), the samples, run state
 * and checkpoints, events, the device transcript and post-stage artifacts.
 *
 * One writer connection appends samples through gn_writer in batched transactions with a
 * durable commit at a fixed interval (WAL, synchronous=FULL); any number of read-only
 * connections (gn_store_open with GN_STORE_RDONLY) read while it runs. The schema is
 * versioned with PRAGMA user_version and migrated forward on a read-write open. */
#ifndef GN_STORE_H
#define GN_STORE_H

#include "base.h"

#include <stdint.h>

typedef struct sqlite3 sqlite3;

/* Schema version this build writes (PRAGMA user_version after migration). */
#define GN_STORE_SCHEMA_VERSION 4

enum { GN_STORE_RDONLY = 0, GN_STORE_RW = 1 };

typedef struct gn_store gn_store;

/* Open (RW: create if missing, migrate to GN_STORE_SCHEMA_VERSION, WAL) or open read-only.
 * A database written by a newer gonio (user_version too high) is refused, never touched. */
int gn_store_open(gn_store **out, const char *path, int mode, gn_err *e);

/* Close; rolls back an open transaction. NULL is fine. */
void gn_store_close(gn_store *s);

/* The underlying connection, for module-internal readers and tests. */
sqlite3 *gn_store_db(gn_store *s);

/* Transactions on the store's connection. begin is BEGIN IMMEDIATE (takes the write lock
 * at once, so a concurrent writer is reported here, not on the first insert). */
int gn_store_begin(gn_store *s, gn_err *e);
int gn_store_commit(gn_store *s, gn_err *e);
void gn_store_rollback(gn_store *s);
int gn_store_in_txn(const gn_store *s);

/* A new run. origin: "import", "goniod" or "sim". meta_json may be NULL (an object text).
 * Also creates its run_state row in `state`. */
typedef struct gn_run_new {
    const char *origin;
    const char *sample_name;
    const char *sample_label;
    const char *plan_json;
    const char *meta_json;
    const char *state; /* "idle", "running", ..., "done" */
} gn_run_new;
int gn_store_run_create(gn_store *s, const gn_run_new *r, int64_t *id, gn_err *e);

/* A new stream of a run. kind: "primary", "dark", "reference", "monitor", "beam".
 * hemisphere: 'r', 't' or 0 (none). quantity: "BSDF", "DSF", "BRDF", "BTDF", "raw".
 * header_json: a JSON array of [key, value] pairs (the source file's header), or NULL. */
typedef struct gn_stream_new {
    int64_t run;
    const char *kind;
    double theta_i, phi_i;
    int hemisphere;
    const char *quantity;
    const char *unit;
    int channels;
    double upphi;
    int normalised;
    const char *source;
    const char *header_json;
} gn_stream_new;
int gn_store_stream_create(gn_store *s, const gn_stream_new *st, int64_t *id, gn_err *e);

/* One sample. NAN in an optional field (t, v[1..2] beyond channels, ax, integ, monitor, sigma)
 * and gain < 0 are stored as NULL. */
typedef struct gn_sample {
    int64_t stream;
    double t;          /* seconds on the run clock */
    double theta, phi; /* output direction, pab-opto degrees */
    double v[3];       /* value(s); channels of the stream */
    double ax[4];      /* axis positions at the reading, degrees */
    int gain;          /* detector gain range index */
    double integ;      /* integration time, s */
    double monitor;    /* reference monitor reading */
    uint32_t flags;    /* GN_SAMPLE_* bits */
    double sigma;      /* uncertainty (1 σ) of v[0], its unit; NAN (NULL) for raw samples */
} gn_sample;

/* Fill a sample with "absent" in every optional field. */
void gn_sample_init(gn_sample *smp);

enum {
    GN_SAMPLE_SATURATED = 1u << 0,
    GN_SAMPLE_AFTER_RESUME = 1u << 1, /* first point after a recovered resume */
    GN_SAMPLE_REMEASURED = 1u << 2,
    GN_SAMPLE_INCOMPLETE = 1u << 3, /* of a step a fault cut short that the plan kept (flag) */
};

/* The batched writer. commit_interval_s > 0: a durable commit whenever that much time has
 * passed since the last one (checked on every put); <= 0: one transaction that only
 * gn_writer_commit / gn_writer_close commit (an import that must land whole or not at all).
 * One writer per store at a time (GN_ESTATE otherwise). It counts the samples it puts per
 * stream and adds the counts to the per-stream totals inside the transaction, when it is
 * committed through gn_store_commit or gn_writer_commit; gn_store_rollback or
 * gn_writer_rollback forget them. Deletes (any SQL) are counted by the schema itself.
 * Do not ROLLBACK TO a savepoint taken before gn_writer_put calls: the counts would keep
 * them (gn_store_run_finish recounts a run exactly). */
typedef struct gn_writer gn_writer;
int gn_writer_open(gn_writer **out, gn_store *s, double commit_interval_s, gn_err *e);

/* Append one sample; *seq (may be NULL) gets its global sequence number (sample.id). */
int gn_writer_put(gn_writer *w, const gn_sample *smp, int64_t *seq, gn_err *e);

/* Commit now (durable) and start the next batch lazily. */
int gn_writer_commit(gn_writer *w, gn_err *e);

/* Throw away everything since the last commit. */
void gn_writer_rollback(gn_writer *w);

typedef struct gn_writer_stats {
    int64_t rows;         /* samples appended */
    int64_t commits;      /* durable commits done */
    double worst_commit_s;/* longest single COMMIT */
    double total_commit_s;
} gn_writer_stats;
void gn_writer_stats_get(const gn_writer *w, gn_writer_stats *st);

/* Commit what is pending and free the writer. NULL is fine. */
int gn_writer_close(gn_writer *w, gn_err *e);

/* Summary of a run, for listings. */
typedef struct gn_run_info {
    int64_t id;
    char uuid[40];
    char created[32];
    char origin[16];
    char state[24];
    char sample_name[128];
    int64_t streams;
    int64_t samples;
} gn_run_info;

/* Call fn for every run in id order; stops early and returns fn's value if non-zero. */
int gn_store_runs(gn_store *s, int (*fn)(void *ctx, const gn_run_info *ri), void *ctx,
                  gn_err *e);

/* Look a run up by id; GN_ENOTFOUND if absent. */
int gn_store_run_get(gn_store *s, int64_t id, gn_run_info *ri, gn_err *e);

/* The run's meta JSON text (malloc'd, the caller frees; *meta = NULL when the run has none)
 * and replacing it (meta_json an object text, or NULL). GN_ENOTFOUND for no such run. */
int gn_store_run_meta(gn_store *s, int64_t run, char **meta, gn_err *e);
int gn_store_run_meta_set(gn_store *s, int64_t run, const char *meta_json, gn_err *e);
/* The plan JSON a goniod run executed (malloc'd; NULL for an imported run). */
int gn_store_run_plan(gn_store *s, int64_t run, char **plan, gn_err *e);

/* Delete one stream and its samples (cascade), inside the caller's transaction or its own. */
int gn_store_stream_delete(gn_store *s, int64_t stream, gn_err *e);

/* Delete a run and everything that belongs to it, inside the caller's transaction or its own. */
int gn_store_run_delete(gn_store *s, int64_t id, gn_err *e);

/* A stream as stored; strings point into storage valid only during the callback. */
typedef struct gn_stream_info {
    int64_t id, run;
    const char *kind;
    double theta_i, phi_i;
    int hemisphere; /* 'r', 't' or 0 */
    const char *quantity;
    const char *unit; /* may be NULL */
    int channels;
    double upphi;
    int normalised;
    const char *source;      /* may be NULL */
    const char *header_json; /* may be NULL */
    int64_t samples;
} gn_stream_info;

/* Call fn for every stream of a run in id order (early stop as gn_store_runs). */
int gn_store_streams(gn_store *s, int64_t run, int (*fn)(void *ctx, const gn_stream_info *si),
                     void *ctx, gn_err *e);

/* Call fn for every sample of a stream in sequence order (early stop as gn_store_runs). */
int gn_store_samples(gn_store *s, int64_t stream, int (*fn)(void *ctx, const gn_sample *smp),
                     void *ctx, gn_err *e);

/* Build the read indexes (sample by stream) that acquisition does without: the sample
 * table is append-only and indexed after a run or import, which keeps ingest fast.
 * Idempotent; call inside or outside a transaction. */
int gn_store_index(gn_store *s, gn_err *e);

/* Samples of a run's streams of one kind ("primary", "dark", ...; NULL = every stream)
 * in *n, from the per-stream counts the schema keeps exact on every insert and delete
 * (no scan of the sample table: microseconds for a two-day run). Also what gn_run_info
 * and gn_stream_info report as samples. */
int gn_store_run_count(gn_store *s, int64_t run, const char *kind, int64_t *n, gn_err *e);

/* The end of a run (done, failed or aborted; also after an import): call once on the
 * writer's connection (the store the gn_writer / writer thread uses), after the run's
 * last samples, outside a transaction or inside one (it then commits with it). Builds
 * what readers need and acquisition went without: the sample-by-stream index
 * (gn_store_index), so exports, `gonio show` and the fits read a stream without scanning
 * the table; then recounts the run's streams over it, so its counts are exact even after
 * raw SQL. Idempotent. The first call on a session takes one pass over the sample table
 * (bench_runs prints the figures: 0.8–1.8 s per million samples here, by load); the
 * index is then kept up by later inserts. Listings (counts) are fast without it.
 * 0, or GN_EDB with the message in e. */
int gn_store_run_finish(gn_store *s, int64_t run, gn_err *e);

/* PRAGMA integrity_check == "ok" → 0, else GN_EDB with the first problem in e. */
int gn_store_check(gn_store *s, gn_err *e);

/* Current UTC time as ISO 8601 "YYYY-MM-DDTHH:MM:SS.mmmZ" (the store's time format). */
void gn_store_now_iso(char *buf, size_t n);

/* Seconds on a monotonic clock (for commit pacing and benchmarks). */
double gn_store_monotonic(void);

/* ---- post-stage artifacts (artifact.c) ---- */

/* One artifact row to add. created NULL: now. path, content, metrics may be NULL. */
typedef struct gn_artifact_new {
    int64_t run;
    const char *stage, *kind;
    const char *created;
    const char *path;
    const void *content;
    size_t content_len;
    const char *metrics; /* JSON object text */
    double wall_s;
    long peak_rss_kb;
} gn_artifact_new;

/* Append one row (inside the caller's transaction, or on its own). */
int gn_store_artifact_add(gn_store *s, const gn_artifact_new *a, int64_t *id, gn_err *e);

/* An artifact row as stored; pointers valid only during the callback. */
typedef struct gn_artifact_info {
    int64_t id, run;
    const char *stage, *kind, *created;
    const char *path;    /* may be NULL */
    const void *content; /* may be NULL */
    size_t content_len;
    const char *metrics; /* may be NULL */
    double wall_s;
    long peak_rss_kb;
} gn_artifact_info;

/* Call fn for every artifact of a run (of one stage, or all when stage is NULL) in id
 * order (early stop as gn_store_runs). */
int gn_store_artifacts(gn_store *s, int64_t run, const char *stage,
                       int (*fn)(void *ctx, const gn_artifact_info *ai), void *ctx, gn_err *e);

/* Number of artifact rows of a run. */
int gn_store_artifact_count(gn_store *s, int64_t run, int64_t *n, gn_err *e);

/* Remove artifact row id of run (its files are the caller's); *gone 1 when a row went. */
int gn_store_artifact_delete(gn_store *s, int64_t run, int64_t id, int *gone, gn_err *e);

/* The highest sample id of a stream (0: no samples): with the per-stream count, a cheap
 * witness that its samples changed. Fast once the sample index exists (gn_store_index). */
int gn_store_stream_last_sample(gn_store *s, int64_t stream, int64_t *id, gn_err *e);

/* ---- the device transcript (transcript.c) ---- */

/* One device exchange (defined in drivers/drivers.h: time, device, op, request and
 * response JSON texts, rc); the store only keeps them. */
typedef struct gn_xrec gn_xrec;

/* Append n exchanges of a run in order, atomically: inside the caller's (or the batched
 * writer's) transaction when one is open, else in one transaction of their own. */
int gn_store_transcript_add(gn_store *s, int64_t run, const gn_xrec *x, size_t n, gn_err *e);

/* Call fn for every exchange of a run in seq (recording) order; the strings live only
 * during the call. Early stop as gn_store_runs. */
int gn_store_transcript_each(gn_store *s, int64_t run, int (*fn)(void *ctx, const gn_xrec *x),
                             void *ctx, gn_err *e);

/* Number of exchanges of a run in *n. */
int gn_store_transcript_count(gn_store *s, int64_t run, int64_t *n, gn_err *e);

#endif
