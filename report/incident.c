/* incident.c — the per-incident-direction section: for a few incident directions of the
 * data, one figure of false-colour hemisphere disks (measured samples as dots, the Walter
 * fit and the interpolant as fields, all on one log10 colour scale per side, and the
 * fit's residual log10(f_fit / measured) at the samples on a diverging scale), one row per
 * measured side; and one figure of in-plane curves (φo = φi and φi + 180°) of the measured
 * samples near the plane and of each representation. */
#include "internal.h"
#include "hemi.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PLANE_TOL_DEG 0.5 /* samples within this angle of the plane count as in-plane (×3,
                             ×9 when fewer than 20 are that close) */
#define DECADES 4.0       /* colour range below the maximum */

static int group_of(const rp_ctx *c, double th, double ph, int hemi)
{
    for (size_t g = 0; g < c->d.ngroups; g++) {
        const gn_fit_group *G = &c->d.groups[g];
        if (G->hemisphere == hemi && fabs(G->theta_i - th) < 1e-6 && fabs(G->phi_i - ph) < 1e-6)
            return (int)g;
    }
    return -1;
}

/* Points of group g: disk coordinates, values, the incident direction of the first. */
typedef struct pts {
    size_t n;
    double *x, *y, *v, *res;
    double i[3];
} pts;

static int pts_load(const rp_ctx *c, int g, pts *p)
{
    memset(p, 0, sizeof *p);
    size_t n = 0;
    for (size_t k = 0; k < c->d.n; k++)
        n += c->d.s[k].group == g;
    p->x = malloc((n + 1) * sizeof *p->x);
    p->y = malloc((n + 1) * sizeof *p->y);
    p->v = malloc((n + 1) * sizeof *p->v);
    p->res = malloc((n + 1) * sizeof *p->res);
    if (!p->x || !p->y || !p->v || !p->res)
        return GN_ENOMEM;
    for (size_t k = 0; k < c->d.n; k++) {
        const gn_fit_sample *s = &c->d.s[k];
        if (s->group != g)
            continue;
        if (p->n == 0)
            memcpy(p->i, s->i, sizeof p->i);
        p->x[p->n] = s->o[0];
        p->y[p->n] = s->o[1];
        p->v[p->n] = s->y;
        double f = c->src[0].eval(c->src[0].ctx, s->i, s->o);
        p->res[p->n] = s->y > 0 && f > 0 ? log10(f / s->y) : NAN;
        p->n++;
    }
    return 0;
}

static void pts_free(pts *p)
{
    free(p->x), free(p->y), free(p->v), free(p->res);
}

static double maxv(const double *v, size_t n)
{
    double m = 0;
    for (size_t k = 0; k < n; k++)
        if (isfinite(v[k]) && v[k] > m)
            m = v[k];
    return m;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Full scale of a residual map: the 95th percentile of |r| rounded up to 1, 2 or 5 × 10^k
 * (at least 0.01, at most 2 decades). */
static double res_scale(const double *r, size_t n)
{
    double *a = malloc((n + 1) * sizeof *a);
    size_t m = 0;
    for (size_t k = 0; a && k < n; k++)
        if (isfinite(r[k]))
            a[m++] = fabs(r[k]);
    double q = 0.01;
    if (m) {
        qsort(a, m, sizeof *a, cmp_d);
        q = a[(size_t)(0.95 * (m - 1))];
    }
    free(a);
    if (q < 0.01)
        q = 0.01;
    double p = pow(10, floor(log10(q))), s = q / p;
    q = (s <= 1 ? 1 : s <= 2 ? 2 : s <= 5 ? 5 : 10) * p;
    return q > 2 ? 2 : q;
}

/* One row of the hemisphere figure at y centre cy. */
static void hemi_row(rp_ctx *c, cairo_t *cr, double cy, const pts *p, int back, const char *side)
{
    const int rad = 90;
    double hi = log10(fmax(maxv(p->v, p->n), 1e-12)), lo = hi - DECADES;
    double *t = malloc((p->n + 1) * sizeof *t);
    for (size_t k = 0; k < p->n; k++)
        t[k] = p->v[k] > 0 ? (log10(p->v[k]) - lo) / (hi - lo) : 0;
    double size = 1.6 * rad * sqrt(M_PI / (double)(p->n ? p->n : 1));
    size = size < 3 ? 3 : size > 9 ? 9 : size;
    char title[96];
    snprintf(title, sizeof title, "%s: measured (%zu samples)", side, p->n);
    rp_hemi_dots(cr, 130, cy, rad, p->x, p->y, t, p->n, 0, size);
    rp_hemi_frame(cr, 130, cy, rad, title);
    for (int m = 0; m < 2; m++) {
        double cx = 350 + 220 * m;
        if (!c->have[m]) {
            rp_text(cr, cx, cy, "(no artifact)", 11, 1, 0);
            continue;
        }
        rp_slice sl;
        rp_slice_open(&sl, &c->src[m], p->i);
        rp_hemi_field(cr, cx, cy, rad, back, lo, hi, rp_slice_eval, &sl);
        rp_slice_close(&sl);
        snprintf(title, sizeof title, "%s: %s", side, rp_repr_name[m]);
        rp_hemi_frame(cr, cx, cy, rad, title);
    }
    rp_colorbar(cr, 690, cy - rad, 14, 2 * rad, lo, hi, 1, 0, "BSDF 1/sr");
    double fs = res_scale(p->res, p->n);
    for (size_t k = 0; k < p->n; k++)
        t[k] = p->res[k] / fs;
    rp_hemi_dots(cr, 870, cy, rad, p->x, p->y, t, p->n, 1, size);
    snprintf(title, sizeof title, "%s: log10(fit / measured)", side);
    rp_hemi_frame(cr, 870, cy, rad, title);
    rp_colorbar(cr, 990, cy - rad, 14, 2 * rad, -fs, fs, 0, 1, "decades");
    free(t);
}

/* In-plane curves of one side into axes a. */
static void plane_panel(rp_ctx *c, cairo_t *cr, rp_axes *a, const pts *p, int g, int back,
                        const char *title)
{
    (void)back;
    const gn_fit_group *G = &c->d.groups[g];
    /* measured points near the plane: x = signed angle from the normal of the out side,
     * negative on the incident side (φo ≈ φi), positive opposite (φo ≈ φi + 180°) */
    double *mx = malloc((p->n + 1) * sizeof *mx), *my = malloc((p->n + 1) * sizeof *my);
    double pn[3] = {-sin(G->phi_i * M_PI / 180), cos(G->phi_i * M_PI / 180), 0};
    double tol = PLANE_TOL_DEG;
    int nm = 0;
    for (int pass = 0; pass < 3 && nm < 20; pass++, tol *= 3) {
        nm = 0;
        for (size_t k = 0; k < c->d.n; k++) {
            const gn_fit_sample *s = &c->d.s[k];
            if (s->group != g)
                continue;
            double off = asin(fmin(1, fabs(s->o[0] * pn[0] + s->o[1] * pn[1]))) * 180 / M_PI;
            if (off > tol)
                continue;
            double th = acos(fmin(1, fabs(s->o[2]))) * 180 / M_PI;
            /* the side of the normal: towards the light (φo ≈ φi) is negative */
            double along = s->o[0] * cos(G->phi_i * M_PI / 180) + s->o[1] * sin(G->phi_i * M_PI / 180);
            mx[nm] = along >= 0 ? -th : th;
            my[nm++] = s->y;
        }
    }
    tol /= 3;
    enum { NX = 357 };
    double x[NX], y[4][NX];
    for (int k = 0; k < NX; k++)
        x[k] = -89 + 0.5 * k;
    double lo = INFINITY, hi = 0;
    for (int m = 0; m < 3; m++) {
        for (int k = 0; k < NX; k++)
            y[m][k] = NAN;
        if (!c->have[m])
            continue;
        rp_slice sl;
        rp_slice_open(&sl, &c->src[m], p->i);
        for (int k = 0; k < NX; k++) {
            double th = fabs(x[k]), ph = x[k] < 0 ? G->phi_i : G->phi_i + 180;
            double o[3];
            gn_dir_from_pab(back ? 180 - th : th, ph, o);
            y[m][k] = rp_slice_eval(&sl, o);
            if (y[m][k] > hi)
                hi = y[m][k];
        }
        rp_slice_close(&sl);
    }
    for (int k = 0; k < nm; k++)
        if (my[k] > hi)
            hi = my[k];
    hi = hi > 0 ? hi : 1;
    lo = 2 * hi * pow(10, -DECADES - 0.5);
    a->ymin = lo, a->ymax = 30 * hi; /* headroom for the legend */
    rp_axes_draw(cr, a, "signed θo in the plane of incidence (deg; < 0: φo = φi)",
                 "BSDF (1/sr)", title);
    static const int dash[3] = {0, 1, 0};
    for (int m = 0; m < 3; m++)
        rp_line(cr, a, x, y[m], NX, rp_series[m + 1], m == 2 ? 1.2 : 1.8, dash[m]);
    rp_points(cr, a, mx, my, nm, rp_series[0], 2.2, 0);
    char ml[64];
    snprintf(ml, sizeof ml, "measured (≤ %.2g° off plane)", tol);
    rp_legend_item it[4] = {{ml, rp_series[0], 1, 0, 0},
                            {"Walter fit", rp_series[1], 0, 0, 0},
                            {"interpolant", rp_series[2], 0, 0, 1},
                            {"tensor tree", rp_series[3], 0, 0, 0}};
    /* the legend where it hides the fewest points of the curves and samples */
    int np = 0;
    double *ax = malloc((size_t)(3 * NX + nm + 1) * sizeof *ax);
    double *ay = malloc((size_t)(3 * NX + nm + 1) * sizeof *ay);
    for (int m = 0; ax && ay && m < 3; m++)
        for (int k = 0; k < NX; k++)
            ax[np] = x[k], ay[np++] = y[m][k];
    for (int k = 0; ax && ay && k < nm; k++)
        ax[np] = mx[k], ay[np++] = my[k];
    rp_legend(cr, a, it, 4, ax && ay ? rp_legend_corner(cr, a, it, 4, ax, ay, np) : 1);
    free(ax), free(ay);
    free(mx), free(my);
}

int rp_incident(rp_ctx *c, gn_err *e)
{
    double th[64], ph[64];
    int max = c->o->max_incident > 0 ? c->o->max_incident : 4;
    int n = rp_incidents(c, max > 64 ? 64 : max, th, ph);
    rp_heading(c, 2, "Per incident direction: measured, Walter fit and interpolant");
    rp_para(c, "Hemisphere disks show the outgoing hemisphere as the disk of the directions' "
               "(x, y) (orthographic, equal projected solid angle), seen from the front: +x right "
               "(φ = 0), +y up; dashed rings at θ = 30° and 60°. Colour is log10 of the BSDF over "
               "%.0f decades below the largest measured value. The residual disk shows "
               "log10(f_fit / measured) at each sample (grey: measured value ≤ 0), full scale the "
               "95th percentile of its magnitude. %d of the run's "
               "incident directions are shown.",
            DECADES, n);
    int rc = 0;
    for (int k = 0; k < n && !rc; k++) {
        rp_progress(c, "hemisphere plots", (double)k / n);
        int gr = group_of(c, th[k], ph[k], 'r'), gt = group_of(c, th[k], ph[k], 't');
        int rows = (gr >= 0) + (gt >= 0);
        char name[64], title[160];
        snprintf(title, sizeof title, "Incident θi = %g°, φi = %g°", th[k], ph[k]);
        rp_heading(c, 3, title);
        cairo_t *cr = rp_canvas(1060, 40 + 250 * rows);
        cairo_set_source_rgb(cr, 0, 0, 0);
        rp_text(cr, 530, 18, title, 14, 1, 0);
        pts p[2];
        int gs[2] = {gr, gt}, ok[2] = {0, 0};
        int row = 0;
        for (int s = 0; s < 2 && !rc; s++) {
            if (gs[s] < 0)
                continue;
            if (pts_load(c, gs[s], &p[s])) {
                pts_free(&p[s]);
                rc = gn_err_set(e, GN_ENOMEM, "report: out of memory");
                break;
            }
            ok[s] = 1;
            hemi_row(c, cr, 40 + 110 + 250 * row++, &p[s], s, s ? "T" : "R");
        }
        snprintf(name, sizeof name, "hemi_%02d.png", k);
        if (!rc)
            rc = rp_save(cr, c->r->out_dir, name, c->r, e);
        else
            cairo_destroy(cr);
        if (!rc)
            rc = rp_image(c, name, title, e);
        /* in-plane curves */
        if (!rc) {
            cr = rp_canvas(1060, 400);
            int col = 0;
            for (int s = 0; s < 2; s++) {
                if (!ok[s])
                    continue;
                rp_axes a = {.x = 95 + 520 * col++, .y = 40, .w = 420, .h = 300, .xmin = -90,
                             .xmax = 90, .ylog = 1};
                char t2[96];
                snprintf(t2, sizeof t2, "%s, θi = %g°: in-plane", s ? "transmission" : "reflection",
                         th[k]);
                plane_panel(c, cr, &a, &p[s], gs[s], s, t2);
            }
            snprintf(name, sizeof name, "plane_%02d.png", k);
            rc = rp_save(cr, c->r->out_dir, name, c->r, e);
            if (!rc)
                rc = rp_image(c, name, "in-plane curves", e);
        }
        for (int s = 0; s < 2; s++)
            if (ok[s])
                pts_free(&p[s]);
    }
    return rc;
}
