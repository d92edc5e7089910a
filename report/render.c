/* render.c — a Figure-3-like preview (Ward, Kurt & Bonneel 2014): the sample as a square
 * window (side 1, in the z = 0 plane, front +z) between a pinhole camera on its back side
 * and, on its front side, a bright disc light (radius 8°, at θ = 30°, φ = 0) over a dim
 * uniform sky. Direct lighting only: every pixel that sees the window gets
 *   L(o) = Σ_disc f(i_k, o) L_disc cos θ_k Ω_disc / N_disc + Σ_sky f(i_k, o) L_sky π / N_sky
 * with i_k stratified over the disc (polar strata) and over the front hemisphere
 * (Shirley–Chiu strata, equal projected solid angle), o the direction to the camera. The
 * camera looks along the transmitted lobe of the light. Rendered from each
 * representation with one exposure (set by the Walter image), side by side with the
 * difference |tensor tree − Walter| in false colour. */
#include "internal.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define DISC_THETA 30.0
#define DISC_RAD 8.0
#define DISC_L 100.0
#define SKY_L 0.5
#define ND_R 3 /* disc strata: radial × azimuthal */
#define ND_A 6
#define NS 10 /* sky strata per side of the square */
#define NL (ND_R * ND_A + NS * NS)

typedef struct lights {
    double i[NL][3];
    double w[NL]; /* radiance × cos θ × solid angle per sample */
} lights;

static void make_lights(lights *L)
{
    int k = 0;
    double c0 = cos(DISC_RAD * M_PI / 180);
    double omega = 2 * M_PI * (1 - c0);
    double ax[3];
    gn_dir_from_pab(DISC_THETA, 0, ax);
    /* frame about the disc axis */
    double t1[3] = {ax[2], 0, -ax[0]}, t2[3] = {0, 1, 0};
    for (int a = 0; a < ND_R; a++)
        for (int b = 0; b < ND_A; b++) {
            double cu = 1 - (a + 0.5) / ND_R * (1 - c0); /* uniform in solid angle */
            double su = sqrt(1 - cu * cu), ph = 2 * M_PI * (b + 0.5 * (a & 1 ? 1.5 : 0.5)) / ND_A;
            for (int d = 0; d < 3; d++)
                L->i[k][d] = cu * ax[d] + su * (cos(ph) * t1[d] + sin(ph) * t2[d]);
            L->w[k] = DISC_L * L->i[k][2] * omega / (ND_R * ND_A);
            k++;
        }
    for (int a = 0; a < NS; a++)
        for (int b = 0; b < NS; b++) {
            double d[2];
            gn_sc_square_to_disk((a + 0.5) / NS, (b + 0.5) / NS, d);
            double z = sqrt(fmax(0, 1 - d[0] * d[0] - d[1] * d[1]));
            L->i[k][0] = d[0], L->i[k][1] = d[1], L->i[k][2] = z;
            L->w[k] = SKY_L * M_PI / (NS * NS);
            k++;
        }
}

typedef struct cam {
    double c[3], f[3], r[3], u[3], tanh;
} cam;

static void norm3(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    v[0] /= n, v[1] /= n, v[2] /= n;
}

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* The camera on the back side along the light's refracted direction (η from the fit). */
static void make_cam(cam *k, double eta)
{
    double st = sin(DISC_THETA * M_PI / 180) / (eta > 1 ? eta : 1);
    double ct = sqrt(1 - st * st);
    double dist = 1.7;
    k->c[0] = -st * dist, k->c[1] = 0, k->c[2] = -ct * dist;
    k->f[0] = -k->c[0], k->f[1] = -k->c[1], k->f[2] = -k->c[2];
    norm3(k->f);
    double up[3] = {0, 1, 0};
    cross(k->f, up, k->r);
    norm3(k->r);
    cross(k->r, k->f, k->u);
    k->tanh = tan(22 * M_PI / 180);
}

/* Radiance image of n × n pixels from src (NAN where the ray misses the window). */
static void render(const gn_bsdf_src *src, const lights *L, const cam *k, int n, double *img)
{
    rp_slice sl[NL];
    for (int j = 0; j < NL; j++)
        rp_slice_open(&sl[j], src, L->i[j]);
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            double u = (2 * (x + 0.5) / n - 1) * k->tanh, v = (1 - 2 * (y + 0.5) / n) * k->tanh;
            double d[3];
            for (int a = 0; a < 3; a++)
                d[a] = k->f[a] + u * k->r[a] + v * k->u[a];
            norm3(d);
            double t = d[2] > 1e-9 ? -k->c[2] / d[2] : -1;
            double px = k->c[0] + t * d[0], py = k->c[1] + t * d[1];
            if (t <= 0 || fabs(px) > 0.5 || fabs(py) > 0.5) {
                img[y * n + x] = NAN;
                continue;
            }
            double o[3] = {-d[0], -d[1], -d[2]};
            double s = 0;
            for (int j = 0; j < NL; j++)
                s += L->w[j] * rp_slice_eval(&sl[j], o);
            img[y * n + x] = s;
        }
    for (int j = 0; j < NL; j++)
        rp_slice_close(&sl[j]);
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The 99th percentile of the finite values (the exposure's white point). */
static double white_of(const double *img, int n)
{
    double *v = malloc((size_t)n * sizeof *v);
    int m = 0;
    for (int k = 0; v && k < n; k++)
        if (isfinite(img[k]))
            v[m++] = img[k];
    double w = 1;
    if (m) {
        qsort(v, (size_t)m, sizeof *v, cmp_d);
        w = v[(int)(0.99 * (m - 1))];
    }
    free(v);
    return w > 0 ? w : 1;
}

/* Paint an image at (x0, y0): tone-mapped grey (mode 0, exposure white) or false colour
 * of value / white in [0, 1] (mode 1). */
static void paint(cairo_t *cr, const double *img, int n, double x0, double y0, double white,
                  int mode)
{
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, n, n);
    cairo_surface_flush(s);
    unsigned char *d = cairo_image_surface_get_data(s);
    int stride = cairo_image_surface_get_stride(s);
    for (int y = 0; y < n; y++) {
        uint32_t *row = (uint32_t *)(d + (size_t)y * stride);
        for (int x = 0; x < n; x++) {
            double v = img[y * n + x];
            rp_rgb c;
            if (!isfinite(v))
                c = (rp_rgb){0.12, 0.12, 0.14};
            else if (mode == 0) {
                double g = pow(fmin(1, fmax(0, v / white)), 1 / 2.2);
                c = (rp_rgb){g, g, g * 0.97};
            } else
                c = rp_colormap(v / white);
            row[x] = (uint32_t)(255 * c.r) << 16 | (uint32_t)(255 * c.g) << 8 |
                     (uint32_t)(255 * c.b);
        }
    }
    cairo_surface_mark_dirty(s);
    cairo_set_source_surface(cr, s, x0, y0);
    cairo_paint(cr);
    cairo_surface_destroy(s);
}

int rp_render(rp_ctx *c, gn_err *e)
{
    int n = c->o->quick ? 96 : 200;
    lights L;
    make_lights(&L);
    cam k;
    make_cam(&k, c->rep[0].m.nl.eta);
    double *img[3] = {NULL, NULL, NULL};
    double secs[3] = {0, 0, 0};
    for (int m = 0; m < 3; m++) {
        if (!c->have[m])
            continue;
        rp_progress(c, "window render", m / 3.0);
        img[m] = malloc((size_t)n * n * sizeof(double));
        if (!img[m])
            break;
        double t0 = gn_store_monotonic();
        render(&c->src[m], &L, &k, n, img[m]);
        secs[m] = gn_store_monotonic() - t0;
    }
    int rc = 0;
    if (!img[0] || (c->have[1] && !img[1]) || (c->have[2] && !img[2]))
        rc = gn_err_set(e, GN_ENOMEM, "report: out of memory for the render");
    int other = c->have[2] ? 2 : 1;
    double white = img[0] ? white_of(img[0], n * n) : 1;
    double *diff = rc ? NULL : malloc((size_t)n * n * sizeof(double));
    double dmax = 0;
    if (diff && img[other]) {
        for (int p = 0; p < n * n; p++) {
            diff[p] = fabs(img[other][p] - img[0][p]);
            if (isfinite(diff[p]) && diff[p] > dmax)
                dmax = diff[p];
        }
    }
    if (!rc && !diff)
        rc = gn_err_set(e, GN_ENOMEM, "report: out of memory for the render");
    if (!rc) {
        int gap = 24;
        cairo_t *cr = rp_canvas(4 * (n + gap) + 90, n + 80);
        for (int m = 0; m < 3; m++) {
            double x0 = gap / 2 + m * (n + gap);
            if (img[m])
                paint(cr, img[m], n, x0, 40, white, 0);
            cairo_set_source_rgb(cr, 0, 0, 0);
            char t[64];
            snprintf(t, sizeof t, "%s%s", rp_repr_name[m], img[m] ? "" : " (none)");
            rp_text(cr, x0 + n / 2.0, 26, t, 12, 1, 0);
        }
        double x0 = gap / 2 + 3 * (n + gap);
        double scale = dmax > 0 ? dmax : 1;
        paint(cr, diff, n, x0, 40, scale, 1);
        cairo_set_source_rgb(cr, 0, 0, 0);
        char t[96];
        snprintf(t, sizeof t, "|%s − Walter|", rp_repr_name[other]);
        rp_text(cr, x0 + n / 2.0, 26, t, 12, 1, 0);
        rp_colorbar(cr, x0 + n + 10, 40, 12, n, 0, dmax / white, 0, 0, NULL);
        rp_text(cr, x0 + n + 16, n + 52, "× white", 10, 1, 0);
        snprintf(t, sizeof t, "one exposure for all: white = %.3g (disc radiance %.0f, sky %.1f)", white, DISC_L, SKY_L);
        rp_text(cr, 10, n + 60, t, 11, 0, 0);
        rc = rp_save(cr, c->r->out_dir, "render.png", c->r, e);
    }
    if (!rc) {
        rp_heading(c, 2, "The sample as a window (like Figure 3)");
        rp_para(c, "A pinhole camera on the back side looks through the square sample along the "
                   "refracted direction of a disc light (radius %.0f°, radiance %.0f, at θ = %.0f°) "
                   "over a uniform sky (radiance %.1f); direct lighting only, %d light samples per "
                   "pixel (%d on the disc, %d over the sky), %d × %d pixels. Render times: Walter "
                   "%.2f s, interpolant %.2f s, tensor tree %.2f s. The difference image is "
                   "|%s − Walter| relative to the exposure's white (%.3g at its largest).",
                DISC_RAD, DISC_L, DISC_THETA, SKY_L, NL, ND_R * ND_A, NS * NS, n, n, secs[0],
                secs[1], secs[2], rp_repr_name[other], dmax / white);
        rc = rp_image(c, "render.png", "window render", e);
    }
    for (int m = 0; m < 3; m++)
        free(img[m]);
    free(diff);
    return rc;
}
