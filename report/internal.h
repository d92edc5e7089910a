/* internal.h — what the report's files share, private to report/: a small cairo plotting
 * layer (axes with linear or log scales, lines, points, legends: plot.c), false colour
 * (colour.c), hemisphere disks (hemi.c), the page writers (page.c, base64 in b64.c) and
 * the loaded inputs of one report (rp_ctx). */
#ifndef GN_REPORT_INTERNAL_H
#define GN_REPORT_INTERNAL_H

#include "report.h"
#include "post.h"

#include <cairo.h>
#include <stdio.h>

/* ---- plot.c */

typedef struct rp_rgb {
    double r, g, b;
} rp_rgb;

/* The colours of the series: measured, Walter, interpolant, tensor tree. */
extern const rp_rgb rp_series[4];

/* A plot area on a surface: device rectangle (x, y, w, h) and data ranges. */
typedef struct rp_axes {
    double x, y, w, h;
    double xmin, xmax, ymin, ymax;
    int xlog, ylog;
} rp_axes;

/* A white image surface of w × h pixels and its context (status checked by rp_save). */
cairo_t *rp_canvas(int w, int h);

/* Write the surface of cr to dir/name as PNG and destroy cr; records name in r. */
int rp_save(cairo_t *cr, const char *dir, const char *name, gn_report_result *r, gn_err *e);

/* Device coordinates of a data point (log axes take log10; values ≤ 0 clamp to the min). */
double rp_px(const rp_axes *a, double x);
double rp_py(const rp_axes *a, double y);

/* Frame, ticks with numbers, grid, axis labels and a title above. */
void rp_axes_draw(cairo_t *cr, const rp_axes *a, const char *xlabel, const char *ylabel,
                  const char *title);

/* A polyline through finite points (NAN breaks it); dash 0 solid, 1 dashed. */
void rp_line(cairo_t *cr, const rp_axes *a, const double *x, const double *y, int n, rp_rgb c,
             double width, int dash);

/* Markers: shape 0 dot, 1 circle, 2 square, 3 triangle. */
void rp_points(cairo_t *cr, const rp_axes *a, const double *x, const double *y, int n, rp_rgb c,
               double size, int shape);

/* Legend entries inside a (kind 0 line, 1 marker of shape) at where: 0 top right, 1 top
 * left, 2 bottom left, 3 bottom right. */
typedef struct rp_legend_item {
    const char *label;
    rp_rgb c;
    int kind, shape, dash;
} rp_legend_item;
void rp_legend(cairo_t *cr, const rp_axes *a, const rp_legend_item *it, int n, int where);
/* The corner (as rp_legend's where) whose legend box covers the fewest of the points. */
int rp_legend_corner(cairo_t *cr, const rp_axes *a, const rp_legend_item *it, int n,
                     const double *x, const double *y, int npts);

/* Text at (x, y): align 0 left, 1 centre, 2 right; rotated by angle (radians). */
void rp_text(cairo_t *cr, double x, double y, const char *s, double size, int align,
             double angle);

/* Ranges that cover data: [lo, hi] of finite (and, for log, positive) values. */
void rp_range(const double *v, int n, int logscale, double *lo, double *hi);

/* ---- colour.c */

/* Perceptual sequential map (dark blue → yellow) at t ∈ [0, 1]. */
rp_rgb rp_colormap(double t);
/* Diverging map (blue → white → red) at t ∈ [−1, 1]. */
rp_rgb rp_diverging(double t);

/* A vertical colour bar at (x, y, w, h) labelled in decades log10 lo … hi (log 1) or
 * linearly (log 0); diverging 1 uses rp_diverging over [lo, hi]. */
void rp_colorbar(cairo_t *cr, double x, double y, double w, double h, double lo, double hi,
                 int log, int diverging, const char *label);

/* ---- b64.c */

/* Base64 of n bytes (malloc'd, NUL-terminated; NULL on out of memory). */
char *rp_base64(const unsigned char *p, size_t n);

/* ---- the loaded inputs */

typedef struct rp_ctx {
    const char *db;
    int64_t run;
    const gn_report_opts *o;
    gn_report_result *r;
    gn_process_report pr;
    gn_fit_data d;    /* the run's samples, weights, 10 % held out (seed 1) */
    gn_repr rep[3];   /* Walter fit, interpolant, tensor tree (kind 0: missing) */
    gn_bsdf_src src[3];
    int have[3];
    char path[3][4096];
    int has_t;        /* transmission measured */
    const char *fit_json; /* artifact content */
    double step_base, step_span; /* progress: fraction at the start of a step, its share */
    int stages_started;          /* progress of the stage runner: stages begun */
    FILE *md;
    char *html;       /* growing body of index.html */
    size_t html_len, html_cap;
    int html_oom;     /* a growth of html failed: the page is incomplete */
} rp_ctx;

extern const char *const rp_repr_name[3]; /* "Walter fit", "interpolant", "tensor tree" */

void rp_progress(rp_ctx *c, const char *step, double frac_of_step);

/* One incident direction of a source, evaluated at many outgoing ones (its slice when the
 * source has one): report.c. */
typedef struct rp_slice {
    const gn_bsdf_src *src;
    void *sl;
    double i[3];
} rp_slice;
void rp_slice_open(rp_slice *s, const gn_bsdf_src *src, const double i[3]);
double rp_slice_eval(void *s, const double o[3]); /* s: an rp_slice */
void rp_slice_close(rp_slice *s);

/* The incident directions of the data (distinct θi, φi of the groups, by θi): up to max of
 * them spread evenly, as group indices of their reflection group (or transmission when
 * there is none); returns how many. */
int rp_incidents(const rp_ctx *c, int max, double *theta, double *phi);

/* ---- page.c: both documents at once */
int rp_page_open(rp_ctx *c, gn_err *e);
void rp_heading(rp_ctx *c, int level, const char *text);
void rp_para(rp_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A table: ncols header cells, then nrows × ncols cells (plain text). */
void rp_table(rp_ctx *c, int ncols, int nrows, const char *const *cells);
/* An image of out_dir (embedded in the HTML, a file link in the markdown). */
int rp_image(rp_ctx *c, const char *name, const char *alt, gn_err *e);
int rp_page_close(rp_ctx *c, gn_err *e);

/* ---- the sections */
int rp_table1(rp_ctx *c, gn_err *e);          /* table.c */
int rp_incident(rp_ctx *c, gn_err *e);        /* incident.c */
int rp_albedo(rp_ctx *c, gn_err *e);          /* albedo.c */
int rp_tradeoff(rp_ctx *c, gn_err *e);        /* tradeoff.c */
int rp_render(rp_ctx *c, gn_err *e);          /* render.c */
int rp_acq(rp_ctx *c, gn_err *e);             /* acq.c */

#endif
