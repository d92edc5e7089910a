/* colour.c — the report's false colour: a perceptual sequential map (an approximation of
 * viridis by piecewise-linear control points), a diverging blue–white–red map for
 * residuals, and the colour bar beside each false-colour plot. */
#include "internal.h"

#include <math.h>
#include <stdio.h>

rp_rgb rp_colormap(double t)
{
    static const double cp[9][3] = {
        {0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530},
        {0.207, 0.372, 0.553}, {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551},
        {0.135, 0.659, 0.518}, {0.478, 0.821, 0.318}, {0.993, 0.906, 0.144}};
    if (!isfinite(t))
        return (rp_rgb){0.75, 0.75, 0.75};
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double s = t * 8;
    int k = (int)s;
    if (k >= 8)
        k = 7;
    double f = s - k;
    return (rp_rgb){cp[k][0] + f * (cp[k + 1][0] - cp[k][0]),
                    cp[k][1] + f * (cp[k + 1][1] - cp[k][1]),
                    cp[k][2] + f * (cp[k + 1][2] - cp[k][2])};
}

rp_rgb rp_diverging(double t)
{
    if (!isfinite(t))
        return (rp_rgb){0.75, 0.75, 0.75};
    t = t < -1 ? -1 : t > 1 ? 1 : t;
    if (t < 0)
        return (rp_rgb){1 + t * (1 - 0.13), 1 + t * (1 - 0.40), 1 + t * (1 - 0.75)};
    return (rp_rgb){1 + t * (0.80 - 1), 1 + t * (0.10 - 1), 1 + t * (0.12 - 1)};
}

void rp_colorbar(cairo_t *cr, double x, double y, double w, double h, double lo, double hi,
                 int log, int diverging, const char *label)
{
    cairo_save(cr);
    for (int k = 0; k < (int)h; k++) {
        double t = 1 - (k + 0.5) / h;
        rp_rgb c = diverging ? rp_diverging(2 * t - 1) : rp_colormap(t);
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_rectangle(cr, x, y + k, w, 1.5);
        cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, x, y, w, h);
    cairo_stroke(cr);
    char b[32];
    if (log) {
        /* lo, hi are log10 values: a tick at every integer (every other when many) */
        int k0 = (int)ceil(lo - 1e-9), k1 = (int)floor(hi + 1e-9);
        int every = k1 - k0 > 7 ? 2 : 1;
        for (int k = k0; k <= k1; k += every) {
            double yy = y + h * (1 - (k - lo) / (hi - lo));
            cairo_move_to(cr, x + w, yy);
            cairo_line_to(cr, x + w + 4, yy);
            cairo_stroke(cr);
            if (k >= -2 && k <= 3)
                snprintf(b, sizeof b, "%g", pow(10, k));
            else
                snprintf(b, sizeof b, "1e%d", k);
            rp_text(cr, x + w + 6, yy, b, 10, 0, 0);
        }
    } else {
        for (int k = 0; k <= 4; k++) {
            double v = lo + (hi - lo) * k / 4.0;
            double yy = y + h * (1 - k / 4.0);
            cairo_move_to(cr, x + w, yy);
            cairo_line_to(cr, x + w + 4, yy);
            cairo_stroke(cr);
            snprintf(b, sizeof b, "%.2g", v);
            rp_text(cr, x + w + 6, yy, b, 10, 0, 0);
        }
    }
    if (label)
        rp_text(cr, x + w / 2, y - 10, label, 10, 1, 0);
    cairo_restore(cr);
}
