/* albedo.c — R(θi) and T(θi): the directional-hemispherical reflectance and
 * transmittance of each representation (gn_src_albedo's quadrature over the Shirley–Chiu
 * square) against θi, with the measured hemispheres' estimates as points: the samples
 * binned on a coarser grid of the same square, π × the mean of the cell means. */
#include "internal.h"

#include <math.h>
#include <string.h>

#define NTH 18 /* θi = 0, 5, … 85° */

int rp_albedo(rp_ctx *c, gn_err *e)
{
    int nq = c->o->quick ? 32 : 64;
    double x[NTH], R[3][NTH], T[3][NTH];
    double phi = c->d.ngroups ? c->d.groups[0].phi_i : 0;
    for (int k = 0; k < NTH; k++)
        x[k] = 5.0 * k;
    for (int m = 0; m < 3; m++) {
        rp_progress(c, "R and T curves", m / 3.0);
        for (int k = 0; k < NTH; k++) {
            R[m][k] = T[m][k] = NAN;
            if (!c->have[m])
                continue;
            double i[3];
            gn_dir_from_pab(x[k], phi, i);
            gn_src_albedo(&c->src[m], i, nq, &R[m][k], &T[m][k]);
        }
    }
    /* measured estimates per group: the samples binned into NB × NB cells of the
     * Shirley–Chiu square (equal projected solid angle), π × Σ cell means / NB² over the
     * cells that hold samples (empty cells count 0: unreachable regions are left out) */
    enum { NB = 16 };
    double mr[256], mrx[256], mt[256], mtx[256], cover_min = 1;
    int nr = 0, nt = 0;
    for (size_t g = 0; g < c->d.ngroups && g < 256; g++) {
        double sum[NB * NB] = {0};
        int cnt[NB * NB] = {0};
        for (size_t k = 0; k < c->d.n; k++) {
            const gn_fit_sample *q = &c->d.s[k];
            if (q->group != (int32_t)g || !isfinite(q->y))
                continue;
            double sq[2];
            gn_sc_disk_to_square(q->o[0], q->o[1], sq);
            int a = (int)(sq[0] * NB), b = (int)(sq[1] * NB);
            a = a < 0 ? 0 : a >= NB ? NB - 1 : a;
            b = b < 0 ? 0 : b >= NB ? NB - 1 : b;
            sum[a * NB + b] += q->y;
            cnt[a * NB + b]++;
        }
        double s = 0;
        int covered = 0;
        for (int k = 0; k < NB * NB; k++)
            if (cnt[k]) {
                s += sum[k] / cnt[k];
                covered++;
            }
        s *= M_PI / (NB * NB);
        if ((double)covered / (NB * NB) < cover_min)
            cover_min = (double)covered / (NB * NB);
        const gn_fit_group *G = &c->d.groups[g];
        if (G->hemisphere == 't')
            mtx[nt] = G->theta_i, mt[nt++] = s;
        else
            mrx[nr] = G->theta_i, mr[nr++] = s;
    }
    rp_heading(c, 2, "Directional reflectance R(θi) and transmittance T(θi)");
    rp_para(c, "Curves: each representation integrated over the outgoing hemisphere "
               "(%d × %d midpoint rule on the Shirley–Chiu square, φi = %g°). Points: the measured "
               "hemispheres, the samples binned into %d × %d cells of the same square (equal "
               "projected solid angle), π × the sum of the cell means / %d; cells without samples "
               "count 0 (at least %.0f %% of the cells held samples).",
            nq, nq, phi, NB, NB, NB * NB, 100 * cover_min);
    cairo_t *cr = rp_canvas(1060, 400);
    for (int side = 0; side < 2; side++) {
        double (*v)[NTH] = side ? T : R;
        double all[3 * NTH + 256];
        int na = 0;
        for (int m = 0; m < 3; m++)
            for (int k = 0; k < NTH; k++)
                all[na++] = v[m][k];
        for (int k = 0; k < (side ? nt : nr); k++)
            all[na++] = side ? mt[k] : mr[k];
        double lo, hi;
        rp_range(all, na, 0, &lo, &hi);
        if (lo > 0)
            lo = 0;
        rp_axes a = {.x = 95 + 520 * side, .y = 40, .w = 420, .h = 300, .xmin = 0, .xmax = 90,
                     .ymin = lo, .ymax = hi};
        rp_axes_draw(cr, &a, "incident θi (deg)", side ? "T(θi)" : "R(θi)",
                     side ? "directional transmittance" : "directional reflectance");
        static const int dash[3] = {0, 1, 0};
        for (int m = 0; m < 3; m++)
            rp_line(cr, &a, x, v[m], NTH, rp_series[m + 1], 1.8, dash[m]);
        rp_points(cr, &a, side ? mtx : mrx, side ? mt : mr, side ? nt : nr, rp_series[0], 4, 0);
        rp_legend_item it[4] = {{"measured hemisphere", rp_series[0], 1, 0, 0},
                                {"Walter fit", rp_series[1], 0, 0, 0},
                                {"interpolant", rp_series[2], 0, 0, 1},
                                {"tensor tree", rp_series[3], 0, 0, 0}};
        rp_legend(cr, &a, it, 4, side == 0 ? 1 : 2);
    }
    int rc = rp_save(cr, c->r->out_dir, "albedo.png", c->r, e);
    if (!rc)
        rc = rp_image(c, "albedo.png", "R and T against incidence", e);
    return rc;
}
