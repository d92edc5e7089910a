/* hemi.h — hemisphere disks of the report (hemi.c), private to report/. */
#ifndef GN_REPORT_HEMI_H
#define GN_REPORT_HEMI_H

#include "internal.h"

/* Rings at θ = 30°, 60°, the rim, φ labels and a title below the disk. */
void rp_hemi_frame(cairo_t *cr, double cx, double cy, double rad, const char *title);

/* False colour of log10 f(o) over the disk of radius rad pixels centred at (cx, cy), o on
 * the front (back 0) or back hemisphere; [lo, hi] in log10 units; f ≤ 0 gets the lowest
 * colour. */
void rp_hemi_field(cairo_t *cr, double cx, double cy, int rad, int back, double lo, double hi,
                   double (*f)(void *ctx, const double o[3]), void *ctx);

/* Squares of side size at disk points (x[k], y[k]) coloured by t[k] (sequential map in
 * [0, 1], or diverging in [−1, 1]; NAN grey) on a light grey disk. */
void rp_hemi_dots(cairo_t *cr, double cx, double cy, double rad, const double *x,
                  const double *y, const double *t, size_t n, int diverging, double size);

#endif
