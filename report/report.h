/* report.h — `gonio report`: the error-against-run-time report of one processed run
 * (issue 12 §3). It makes sure the run's post stages have run (the stage runner of
 * post.h, skipping what is unchanged), reads their artifacts (fit JSON, interpolant,
 * tensor-tree XML, each with its stage report: wall seconds, bytes, held-out errors),
 * draws PNG plots with cairo and writes DIR/index.html (self-contained: every image a
 * base64 data: URI, no external CSS/JS) and DIR/report.md (the same, PNGs as files in
 * DIR), plus DIR/report.json (the table's numbers, machine-readable).
 *
 * Content, in order: a table like the paper's Table 1 (storage, run time and held-out
 * error of the measured data, the Walter fit, the interpolant and the tensor tree); per
 * incident direction false-colour hemisphere plots (measured samples, Walter,
 * interpolant, fit residuals) and in-plane curves; R(θi) and T(θi) of each representation
 * with the measured hemispherical estimates; the fit's error over its wall time for
 * several budgets and the tensor tree's error and size over its build time for several
 * resolutions; the acquisition's error against measurement duration — plans of
 * different density derived from the run's, measured on the simulator with the Walter fit
 * as the sample (report/acq.c); a Figure-3-like render of the sample as a window
 * (report/render.c). */
#ifndef GN_REPORT_H
#define GN_REPORT_H

#include "base.h"

#include <stdint.h>

/* Progress: step names what is being drawn, frac in [0, 1] of the whole report. */
typedef void (*gn_report_progress_fn)(void *ctx, const char *step, double frac);

typedef struct gn_report_opts {
    const char *out_dir;       /* DIR (created if missing) */
    const char *artifacts_dir; /* where `gonio process` keeps its files; NULL: the directory of
                                  the run's latest fit artifact, else gonio-run-RUN */
    int max_incident;          /* incident directions plotted (≤ 0: 4) */
    int quick;                 /* 1: fewer budgets and smaller renders (tests) */
    const struct gn_scene *scene; /* the scene `gonio process` ran with (NULL: none), so the
                                     stages run first are that scene's, not every export */
    gn_report_progress_fn progress;
    void *progress_ctx;
} gn_report_opts;

/* One row of the Table-1-like table. NAN where a figure does not apply. */
typedef struct gn_report_row {
    char name[48];
    char what[96];      /* e.g. "12345 samples", "TensorTree3" */
    long long bytes;    /* storage in bytes */
    double seconds;     /* run time of the stage (its artifact's wall_s); NAN for data */
    double rel_rms_r, log_rms_r, rel_rms_t, log_rms_t; /* held-out, per side */
    double rel_rms, log_rms;                           /* held-out, both sides (the fit) */
} gn_report_row;

/* One acquisition plan measured on the simulator with the Walter fit as the sample
 * (report/acq.c): its size, instrument duration and the interpolant's error per side. */
typedef struct gn_report_acq {
    char plan[96];      /* "tracks 8°, 250 Hz, 6 incident" */
    double track_step, peak_step, rate_hz; /* peak_step NAN without peak patches */
    int nincident;
    long long samples;  /* primary samples measured */
    double duration_s;  /* instrument (virtual) clock, start to end */
    double rel_rms_r, rel_rms_t; /* interpolant vs the Walter fit; NAN for an unmeasured side */
    double wall_s;      /* measuring, normalising, interpolating and scoring */
} gn_report_acq;

#define GN_REPORT_MAX_ACQ 4

#define GN_REPORT_ROWS 4
#define GN_REPORT_MAX_IMAGES 48

typedef struct gn_report_result {
    int64_t run;
    char out_dir[4096];       /* absolute */
    char artifacts_dir[4096]; /* as used */
    gn_report_row row[GN_REPORT_ROWS]; /* measured data, Walter, interpolant, tensor tree */
    int nrows;
    int nimages;
    char image[GN_REPORT_MAX_IMAGES][64]; /* PNG file names in out_dir */
    gn_report_acq acq[GN_REPORT_MAX_ACQ]; /* the acquisition plans, sparsest first */
    int nacq;
    double seconds;                       /* wall time of the whole report */
    char timing[512]; /* wall seconds per part: "stages and loading 3.2 s, hemispheres …" */
} gn_report_result;

/* Write the report of run `run` of session database db (see the top of this file).
 * Fails with the stage runner's error when a stage cannot run, GN_EIO when a file cannot
 * be written; the message names the file or the stage. */
int gn_report(const char *db, int64_t run, const gn_report_opts *o, gn_report_result *r,
              gn_err *e);

/* Release the process-wide caches cairo and fontconfig keep for text (so that leak checkers
 * see a clean exit). Call once, at exit, when no cairo object is alive anywhere. */
void gn_report_release_caches(void);

#endif
