/* hemi.c — hemisphere disks: the outgoing hemisphere drawn as the unit disk of the
 * directions' (x, y) (orthographic, equal projected solid angle — the disk RADIANCE's
 * Shirley–Chiu map starts from), seen from the front (+x right, +y up) for both sides. A
 * disk is either a field (a function evaluated at every pixel, false colour of log10 f)
 * or scattered dots (measured samples), with θ = 30° and 60° rings and the φ = 0 mark. */
#include "internal.h"
#include "hemi.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

static uint32_t pack(rp_rgb c)
{
    return (uint32_t)(255 * c.r + 0.5) << 16 | (uint32_t)(255 * c.g + 0.5) << 8 |
           (uint32_t)(255 * c.b + 0.5);
}

void rp_hemi_frame(cairo_t *cr, double cx, double cy, double rad, const char *title)
{
    cairo_save(cr);
    cairo_set_line_width(cr, 0.8);
    double dash[2] = {3, 3};
    cairo_set_source_rgba(cr, 1, 1, 1, 0.6);
    cairo_set_dash(cr, dash, 2, 0);
    for (int k = 1; k <= 2; k++) {
        cairo_new_sub_path(cr);
        cairo_arc(cr, cx, cy, rad * sin(k * M_PI / 6), 0, 2 * M_PI);
        cairo_stroke(cr);
    }
    cairo_set_dash(cr, NULL, 0, 0);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_new_sub_path(cr);
    cairo_arc(cr, cx, cy, rad, 0, 2 * M_PI);
    cairo_stroke(cr);
    rp_text(cr, cx + rad + 3, cy, "φ=0", 9, 0, 0);
    rp_text(cr, cx, cy - rad - 8, "φ=90", 9, 1, 0);
    if (title)
        rp_text(cr, cx, cy + rad + 14, title, 11, 1, 0);
    cairo_restore(cr);
}

void rp_hemi_field(cairo_t *cr, double cx, double cy, int rad, int back, double lo, double hi,
                   double (*f)(void *ctx, const double o[3]), void *ctx)
{
    int n = 2 * rad;
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, n, n);
    unsigned char *d = cairo_image_surface_get_data(s);
    int stride = cairo_image_surface_get_stride(s);
    cairo_surface_flush(s);
    for (int y = 0; y < n; y++) {
        uint32_t *row = (uint32_t *)(d + (size_t)y * stride);
        for (int x = 0; x < n; x++) {
            double u = (x + 0.5 - rad) / rad, v = (rad - y - 0.5) / rad;
            double r2 = u * u + v * v;
            if (r2 >= 1) {
                row[x] = 0;
                continue;
            }
            double z = sqrt(1 - r2);
            double o[3] = {u, v, back ? -z : z};
            double val = f(ctx, o);
            double t = val > 0 ? (log10(val) - lo) / (hi - lo) : 0;
            row[x] = 0xff000000u | pack(rp_colormap(t < 0 ? 0 : t));
        }
    }
    cairo_surface_mark_dirty(s);
    cairo_save(cr);
    cairo_set_source_surface(cr, s, cx - rad, cy - rad);
    cairo_paint(cr);
    cairo_restore(cr);
    cairo_surface_destroy(s);
}

void rp_hemi_dots(cairo_t *cr, double cx, double cy, double rad, const double *x,
                  const double *y, const double *t, size_t n, int diverging, double size)
{
    cairo_save(cr);
    cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
    cairo_new_sub_path(cr);
    cairo_arc(cr, cx, cy, rad, 0, 2 * M_PI);
    cairo_fill(cr);
    for (size_t k = 0; k < n; k++) {
        rp_rgb c = diverging ? rp_diverging(t[k]) : rp_colormap(t[k]);
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_rectangle(cr, cx + rad * x[k] - size / 2, cy - rad * y[k] - size / 2, size, size);
        cairo_fill(cr);
    }
    cairo_restore(cr);
}
