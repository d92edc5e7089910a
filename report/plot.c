/* plot.c — the report's small plotting layer on cairo: a white canvas, axes with linear
 * or decade (log10) ticks, grid, labels, polylines, markers, legends and text. Everything
 * is drawn in device pixels; an rp_axes maps data to them. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const rp_rgb rp_series[4] = {
    {0.10, 0.10, 0.10}, /* measured */
    {0.84, 0.15, 0.16}, /* Walter */
    {0.12, 0.47, 0.71}, /* interpolant */
    {0.17, 0.63, 0.17}, /* tensor tree */
};

cairo_t *rp_canvas(int w, int h)
{
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cairo_t *cr = cairo_create(s);
    cairo_surface_destroy(s); /* cr holds it */
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    return cr;
}

int rp_save(cairo_t *cr, const char *dir, const char *name, gn_report_result *r, gn_err *e)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    cairo_surface_t *s = cairo_get_target(cr);
    cairo_surface_flush(s);
    cairo_status_t st = cairo_status(cr);
    if (st == CAIRO_STATUS_SUCCESS)
        st = cairo_surface_write_to_png(s, path);
    cairo_destroy(cr);
    if (st != CAIRO_STATUS_SUCCESS)
        return gn_err_set(e, GN_EIO, "%s: cannot write the PNG: %s", path,
                          cairo_status_to_string(st));
    if (r->nimages < GN_REPORT_MAX_IMAGES)
        snprintf(r->image[r->nimages++], sizeof r->image[0], "%s", name);
    return 0;
}

static double tr(double v, int lg)
{
    return lg ? log10(v > 0 ? v : 1e-300) : v;
}

double rp_px(const rp_axes *a, double x)
{
    double lo = tr(a->xmin, a->xlog), hi = tr(a->xmax, a->xlog);
    double t = (tr(x, a->xlog) - lo) / (hi - lo);
    return a->x + a->w * t;
}

double rp_py(const rp_axes *a, double y)
{
    double lo = tr(a->ymin, a->ylog), hi = tr(a->ymax, a->ylog);
    double t = (tr(y, a->ylog) - lo) / (hi - lo);
    return a->y + a->h * (1 - t);
}

void rp_text(cairo_t *cr, double x, double y, const char *s, double size, int align,
             double angle)
{
    cairo_save(cr);
    cairo_set_font_size(cr, size);
    cairo_text_extents_t ex;
    cairo_text_extents(cr, s, &ex);
    cairo_translate(cr, x, y);
    cairo_rotate(cr, angle);
    double dx = align == 0 ? 0 : align == 1 ? -ex.x_advance / 2 : -ex.x_advance;
    cairo_move_to(cr, dx, size * 0.35);
    cairo_show_text(cr, s);
    cairo_restore(cr);
}

/* A "nice" step (1, 2 or 5 × 10^k) giving about n intervals over span. */
static double nice_step(double span, int n)
{
    double raw = span / n;
    double p = pow(10, floor(log10(raw)));
    double m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

static void fmt_tick(char *b, size_t n, double v, double step)
{
    if (fabs(v) < step * 1e-9)
        v = 0;
    if (fabs(v) >= 1e5 || (fabs(v) < 1e-3 && v != 0))
        snprintf(b, n, "%.0e", v);
    else if (step >= 1)
        snprintf(b, n, "%.0f", v);
    else
        snprintf(b, n, "%.*f", (int)ceil(-log10(step) - 1e-9), v);
}

static void fmt_decade(char *b, size_t n, int k)
{
    if (k >= -2 && k <= 3)
        snprintf(b, n, "%g", pow(10, k));
    else
        snprintf(b, n, "1e%d", k);
}

/* Ticks of one axis: calls out(value, label) for each. */
static void ticks(double lo, double hi, int lg, int want,
                  void (*out)(void *, double, const char *, int), void *ctx)
{
    char b[32];
    if (lg) {
        int k0 = (int)ceil(log10(lo) - 1e-9), k1 = (int)floor(log10(hi) + 1e-9);
        int every = (k1 - k0) > 8 ? 2 : 1;
        for (int k = k0; k <= k1; k++) {
            fmt_decade(b, sizeof b, k);
            out(ctx, pow(10, k), (k - k0) % every == 0 ? b : NULL, 1);
            for (int m = 2; m <= 9 && k1 - k0 < 5; m++)
                if (pow(10, k) * m <= hi) {
                    snprintf(b, sizeof b, "%g", pow(10, k) * m);
                    out(ctx, pow(10, k) * m, k1 - k0 < 2 && (m == 2 || m == 5) ? b : NULL, 0);
                }
        }
        for (int m = 2; m <= 9 && k1 - k0 < 2; m++) /* below the first decade */
            if (pow(10, k0 - 1) * m >= lo) {
                snprintf(b, sizeof b, "%g", pow(10, k0 - 1) * m);
                out(ctx, pow(10, k0 - 1) * m, m == 2 || m == 5 ? b : NULL, 0);
            }
        if (k1 < k0) { /* inside one decade: label the ends too */
            snprintf(b, sizeof b, "%.2g", lo);
            out(ctx, lo, b, 1);
            snprintf(b, sizeof b, "%.2g", hi);
            out(ctx, hi, b, 1);
        }
        return;
    }
    double st = nice_step(hi - lo, want);
    for (double v = ceil(lo / st - 1e-9) * st; v <= hi + st * 1e-9; v += st) {
        fmt_tick(b, sizeof b, v, st);
        out(ctx, v, b, 1);
    }
}

typedef struct tick_ctx {
    cairo_t *cr;
    const rp_axes *a;
    int xaxis;
} tick_ctx;

static void draw_tick(void *ctx, double v, const char *label, int major)
{
    tick_ctx *t = ctx;
    cairo_t *cr = t->cr;
    const rp_axes *a = t->a;
    double len = major ? 5 : 3;
    if (t->xaxis) {
        double x = rp_px(a, v);
        if (x < a->x - 0.5 || x > a->x + a->w + 0.5)
            return;
        cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
        if (major) {
            cairo_move_to(cr, x, a->y);
            cairo_line_to(cr, x, a->y + a->h);
            cairo_stroke(cr);
        }
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_move_to(cr, x, a->y + a->h);
        cairo_line_to(cr, x, a->y + a->h + len);
        cairo_stroke(cr);
        if (label)
            rp_text(cr, x, a->y + a->h + 14, label, 11, 1, 0);
    } else {
        double y = rp_py(a, v);
        if (y < a->y - 0.5 || y > a->y + a->h + 0.5)
            return;
        cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
        if (major) {
            cairo_move_to(cr, a->x, y);
            cairo_line_to(cr, a->x + a->w, y);
            cairo_stroke(cr);
        }
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_move_to(cr, a->x - len, y);
        cairo_line_to(cr, a->x, y);
        cairo_stroke(cr);
        if (label)
            rp_text(cr, a->x - 7, y, label, 11, 2, 0);
    }
}

void rp_axes_draw(cairo_t *cr, const rp_axes *a, const char *xlabel, const char *ylabel,
                  const char *title)
{
    cairo_save(cr);
    cairo_set_line_width(cr, 1);
    tick_ctx tx = {cr, a, 1}, ty = {cr, a, 0};
    ticks(a->xmin, a->xmax, a->xlog, 6, draw_tick, &tx);
    ticks(a->ymin, a->ymax, a->ylog, 5, draw_tick, &ty);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_rectangle(cr, a->x, a->y, a->w, a->h);
    cairo_stroke(cr);
    if (xlabel)
        rp_text(cr, a->x + a->w / 2, a->y + a->h + 32, xlabel, 12, 1, 0);
    if (ylabel)
        rp_text(cr, a->x - 62, a->y + a->h / 2, ylabel, 12, 1, -M_PI / 2);
    if (title)
        rp_text(cr, a->x + a->w / 2, a->y - 12, title, 13, 1, 0);
    cairo_restore(cr);
}

static void clip_axes(cairo_t *cr, const rp_axes *a)
{
    cairo_rectangle(cr, a->x, a->y, a->w, a->h);
    cairo_clip(cr);
}

void rp_line(cairo_t *cr, const rp_axes *a, const double *x, const double *y, int n, rp_rgb c,
             double width, int dash)
{
    cairo_save(cr);
    clip_axes(cr, a);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, width);
    if (dash) {
        double d[2] = {6, 4};
        cairo_set_dash(cr, d, 2, 0);
    }
    int pen = 0;
    for (int k = 0; k < n; k++) {
        int ok = isfinite(x[k]) && isfinite(y[k]) && (!a->ylog || y[k] > 0) &&
                 (!a->xlog || x[k] > 0);
        if (!ok) {
            pen = 0;
            continue;
        }
        double px = rp_px(a, x[k]), py = rp_py(a, y[k]);
        if (py > a->y + 4 * a->h)
            py = a->y + 4 * a->h;
        if (pen)
            cairo_line_to(cr, px, py);
        else
            cairo_move_to(cr, px, py);
        pen = 1;
    }
    cairo_stroke(cr);
    cairo_restore(cr);
}

static void marker(cairo_t *cr, double x, double y, double s, int shape)
{
    switch (shape) {
    case 1:
        cairo_new_sub_path(cr);
        cairo_arc(cr, x, y, s, 0, 2 * M_PI);
        cairo_stroke(cr);
        break;
    case 2:
        cairo_rectangle(cr, x - s, y - s, 2 * s, 2 * s);
        cairo_fill(cr);
        break;
    case 3:
        cairo_move_to(cr, x, y - s * 1.2);
        cairo_line_to(cr, x + s, y + s * 0.8);
        cairo_line_to(cr, x - s, y + s * 0.8);
        cairo_close_path(cr);
        cairo_fill(cr);
        break;
    default:
        cairo_new_sub_path(cr);
        cairo_arc(cr, x, y, s, 0, 2 * M_PI);
        cairo_fill(cr);
    }
}

void rp_points(cairo_t *cr, const rp_axes *a, const double *x, const double *y, int n, rp_rgb c,
               double size, int shape)
{
    cairo_save(cr);
    clip_axes(cr, a);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, 1.2);
    for (int k = 0; k < n; k++) {
        if (!isfinite(x[k]) || !isfinite(y[k]) || (a->ylog && y[k] <= 0) || (a->xlog && x[k] <= 0))
            continue;
        marker(cr, rp_px(a, x[k]), rp_py(a, y[k]), size, shape);
    }
    cairo_restore(cr);
}

/* The legend box of it[0..n) at corner where. */
static void legend_box(cairo_t *cr, const rp_axes *a, const rp_legend_item *it, int n, int where,
                       double *x0, double *y0, double *bw, double *bh)
{
    cairo_save(cr);
    cairo_set_font_size(cr, 11);
    double wmax = 0;
    for (int k = 0; k < n; k++) {
        cairo_text_extents_t ex;
        cairo_text_extents(cr, it[k].label, &ex);
        if (ex.x_advance > wmax)
            wmax = ex.x_advance;
    }
    cairo_restore(cr);
    *bw = wmax + 40, *bh = 16.0 * n + 8;
    int left = where == 1 || where == 2, bottom = where >= 2;
    *x0 = left ? a->x + 8 : a->x + a->w - *bw - 8;
    *y0 = bottom ? a->y + a->h - *bh - 8 : a->y + 8;
}

int rp_legend_corner(cairo_t *cr, const rp_axes *a, const rp_legend_item *it, int n,
                     const double *x, const double *y, int npts)
{
    int best = 0;
    long bestc = -1;
    for (int w = 0; w < 4; w++) {
        double x0, y0, bw, bh;
        legend_box(cr, a, it, n, w, &x0, &y0, &bw, &bh);
        long cnt = 0;
        for (int k = 0; k < npts; k++) {
            if (!isfinite(x[k]) || !isfinite(y[k]) || (a->ylog && y[k] <= 0) ||
                (a->xlog && x[k] <= 0))
                continue;
            double px = rp_px(a, x[k]), py = rp_py(a, y[k]);
            cnt += px >= x0 && px <= x0 + bw && py >= y0 && py <= y0 + bh;
        }
        if (bestc < 0 || cnt < bestc)
            bestc = cnt, best = w;
    }
    return best;
}

void rp_legend(cairo_t *cr, const rp_axes *a, const rp_legend_item *it, int n, int where)
{
    cairo_save(cr);
    cairo_set_font_size(cr, 11);
    double x0, y0, bw, bh;
    legend_box(cr, a, it, n, where, &x0, &y0, &bw, &bh);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
    cairo_rectangle(cr, x0, y0, bw, bh);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    for (int k = 0; k < n; k++) {
        double y = y0 + 12 + 16.0 * k;
        cairo_set_source_rgb(cr, it[k].c.r, it[k].c.g, it[k].c.b);
        if (it[k].kind == 0) {
            cairo_save(cr);
            cairo_set_line_width(cr, 2);
            if (it[k].dash) {
                double d[2] = {6, 4};
                cairo_set_dash(cr, d, 2, 0);
            }
            cairo_move_to(cr, x0 + 6, y);
            cairo_line_to(cr, x0 + 28, y);
            cairo_stroke(cr);
            cairo_restore(cr);
        } else {
            cairo_set_line_width(cr, 1.2);
            marker(cr, x0 + 17, y, 3.5, it[k].shape);
        }
        cairo_set_source_rgb(cr, 0, 0, 0);
        rp_text(cr, x0 + 34, y, it[k].label, 11, 0, 0);
    }
    cairo_restore(cr);
}

void rp_range(const double *v, int n, int logscale, double *lo, double *hi)
{
    double a = INFINITY, b = -INFINITY;
    for (int k = 0; k < n; k++) {
        if (!isfinite(v[k]) || (logscale && v[k] <= 0))
            continue;
        if (v[k] < a)
            a = v[k];
        if (v[k] > b)
            b = v[k];
    }
    if (!(a <= b)) {
        a = logscale ? 1e-3 : 0;
        b = 1;
    }
    if (logscale) {
        if (b / a < 10) {
            double m = sqrt(a * b);
            a = m / 4;
            b = m * 4;
        }
        a /= 1.4, b *= 1.6;
    } else {
        double pad = (b - a) * 0.06;
        if (pad == 0)
            pad = fabs(a) > 0 ? fabs(a) * 0.1 : 1;
        a -= pad, b += pad;
    }
    *lo = a, *hi = b;
}
