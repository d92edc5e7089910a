/* test_t3s2_splat.c — gn_interp_src_table_map's splats (interp/src.c: each lobe scattered
 * onto the cells of its cut-off cap, 8×8 blocks whose bounding box lies outside the cap
 * skipped) against a direct sum written here: for the walter-iso interpolant at front
 * incidences (and back ones, where walter-iso has no data: every cell must be 0), every cell of
 * tables small enough to have no coarse table (40 and 56 cells a side: padded rows and partial
 * 8-row blocks too), in the projected and the equal-area-reflection layouts, the sum in long double
 * over the query's lobes of a·e^{−k|c − o|²/2} where |c − o|² is within the lobe's cap (2(1 −
 * max(cmin, 1 − ln(1e4)/k)), the float inputs the tables are made from), times the support mask, ÷
 * the cell's cos θ. Only a lobe within float rounding of its cap's edge (|c − o|² within 1e-5
 * relative of the bound) may go either way; the sums must agree to float rounding (1.5e-5 relative
 * plus 1.2e-7 per lobe summed). (With the splat's bounding box at 0.64 × the chord, below the
 * concentric map's Lipschitz bound 0.81, this failed: a 12.6° lobe at 0.9956 of its bound, 1e-4 of
 * its peak, missing at θi 70° projected.) A skipped block that held a cell of a lobe's cap away
 * from its edge would lose more than 1.2e-4 of that lobe's peak there. Cells more grazing than the
 * data's edge hold the smaller of that sum and the edge value of their azimuth (edge_value: sums at
 * the edge ÷ its cos θ, read linearly in azimuth between 1024 points, to 2e-4 relative).
 */
#include "check.h"
#include "../interp/interp_tu.h"
#include "../../interp/internal.h"

#include <stdlib.h>

#define LNCUT 9.2103403719761836L /* ln 1e4: the tables' cut-off below a lobe's peak */

/* Cell (a, b)'s direction (x, y, z ≥ 0) in layout map: the concentric map's disk point,
 * projected (z = √(1 − r²)) or equal-area (r² = 1 − z). */
static void cell_dir(int map, int res, int a, int b, double d[3])
{
    double q[2];
    gn_sc_square_to_disk((a + 0.5) / res, (b + 0.5) / res, q);
    double r2 = q[0] * q[0] + q[1] * q[1];
    if (map == GN_TAB_EQUAL_AREA) {
        r2 = r2 > 1 ? 1 : r2;
        double sc = sqrt(2 - r2);
        d[0] = q[0] * sc, d[1] = q[1] * sc, d[2] = 1 - r2;
        return;
    }
    d[0] = q[0], d[1] = q[1], d[2] = sqrt(fmax(0, 1 - r2));
}

typedef struct stats {
    long cells, lit, bad, edge, capped;
    double worst; /* the largest |table − reference| / tolerance */
} stats;

/* The query's DSF at unit w in the src frame, in long double with the
 * mask: every lobe within its cut-off cap (as gn_ip_qset_eval). */
static long double dsf_at(const ip_qset *qs, int side, const double w[3])
{
    long double s = 0;
    double wm[3] = {w[0], w[1], side ? -w[2] : w[2]}; /* src → mesh frame */
    for (size_t k = 0; k < qs->n; k++) {
        const ip_qlobe *l = &qs->l[k];
        long double dt = (long double)l->c[0] * wm[0] + (long double)l->c[1] * wm[1] +
                         (long double)l->c[2] * wm[2];
        if (dt >= l->cmin)
            s += (long double)l->a * expl((dt - 1) * l->k);
    }
    return qs->son ? s * gn_ip_qset_mask(qs, wm) : s;
}

/* The edge value for a cell d (|z| below the query's edge qs->ze) of hemisphere h, as
 * interp/src.c reads it: linear in azimuth φ between the edge points at φ = 2πj/1024 of
 * the mesh frame (here the src frame: i at φ 0, no rotation), each summed here in long
 * double and divided by the edge's cos θ. */
static long double edge_value(const ip_qset *qs, int side, int h, const double d[3])
{
    double sr = sqrt(1 - qs->ze * qs->ze), u = atan2(d[1], d[0]) / (2 * M_PI) * 1024;
    u = u < 0 ? u + 1024 : u;
    int j = (int)u;
    double t = u - j, fe2[2];
    for (int k = 0; k < 2; k++) {
        double ph = 2 * M_PI * ((j + k) % 1024) / 1024;
        double e[3] = {sr * cos(ph), sr * sin(ph), h ? -qs->ze : qs->ze};
        fe2[k] = (double)(dsf_at(qs, side, e) / qs->ze);
    }
    return (1 - t) * fe2[0] + t * fe2[1];
}

/* One table (res, map) of incidence i (unrotated source: the src frame is the mesh's pab
 * frame, i in the x–z plane at φ 0 so that the ISO rotation is the identity). */
static void one(const gn_interp *ip, const gn_bsdf_src *src, const double i[3], int res, int map,
                stats *st)
{
    size_t n = (size_t)res * res;
    float *tab = malloc(2 * n * sizeof *tab);
    CHECK(tab != NULL);
    if (!tab)
        return;
    CHECK(gn_interp_src_table_map(src, i, res, map, tab) == 0);
    double a3[3] = {i[0], i[1], i[2]}, ii[3];
    gn_ip_norm(a3);
    int side = gn_ip_map(ip, a3, NULL, ii, NULL);
    ip_qset q[2];
    memset(q, 0, sizeof q);
    for (int part = 0; part < 2; part++)
        CHECK(gn_ip_query(&ip->side[side], ii, part, NULL, &q[part]) == 0);
    for (int h = 0; h < 2; h++) {
        /* the part whose lobes light hemisphere h: mesh z > 0 is part 0; the back side's
         * mesh is the src frame mirrored in z */
        int part = (h == 1) != (side != 0);
        int lay = map == GN_TAB_EA_REFL ? (h == side ? GN_TAB_EQUAL_AREA : GN_TAB_PROJECTED) : map;
        const ip_qset *qs = &q[part];
        for (int a = 0; a < res; a++)
            for (int b = 0; b < res; b++) {
                double d[3];
                cell_dir(lay, res, a, b, d);
                double got = tab[(size_t)h * n + (size_t)a * res + b];
                st->cells++;
                if (!(d[2] > 0)) {
                    st->bad += got != 0;
                    continue;
                }
                /* the cell as the kernels see it: float (x, y, |z|); the lobe's centre in
                 * the src frame with its z signed for hemisphere h */
                long double ox = (float)d[0], oy = (float)d[1], oz = (float)d[2];
                long double in = 0, edge = 0;
                long nin = 0;
                for (size_t k = 0; k < qs->n; k++) {
                    const ip_qlobe *l = &qs->l[k];
                    double cz = side ? -l->c[2] : l->c[2]; /* mesh → src frame */
                    int zs = h ? -1 : 1;
                    long double dx = (long double)(float)l->c[0] - ox,
                                dy = (long double)(float)l->c[1] - oy,
                                dz = (long double)(float)(zs * cz) - oz;
                    long double qd = dx * dx + dy * dy + dz * dz;
                    long double cmin = fmaxl(l->cmin, 1 - LNCUT / l->k);
                    long double qmax = (float)(2 * (1 - (double)cmin));
                    long double v = (long double)(float)l->a * expl(-0.5L * l->k * qd);
                    if (qd <= qmax * (1 - 1e-5L) - 1e-9L)
                        in += v, nin++;
                    else if (qd <= qmax * (1 + 1e-5L) + 1e-9L)
                        edge += v, nin++, st->edge++;
                }
                double m = 1;
                if (qs->son) {
                    double w[3] = {d[0], d[1], h ? -d[2] : d[2]};
                    if (side)
                        w[2] = -w[2];
                    gn_ip_norm(w);
                    m = gn_ip_qset_mask(qs, w);
                }
                long double lo = in * m / d[2], hi = (in + edge) * m / d[2];
                if (d[2] < qs->ze) { /* past the data's edge: no more than the edge value */
                    long double fe = edge_value(qs, side, h, d);
                    st->capped += fe * (1 + 2e-4L) < lo; /* the cap binds */
                    lo = fminl(lo, fe * (1 - 2e-4L));
                    hi = fminl(hi, fe * (1 + 2e-4L));
                }
                long double tol = (1.5e-5L + 1.2e-7L * nin) * hi + 1e-30L;
                long double ex = got < lo ? lo - got : got > hi ? got - hi : 0;
                st->lit += hi > 0;
                if (ex > tol) {
                    if (st->bad < 5)
                        printf("  θi %.1f° res %d map %d h %d cell (%d, %d): table %.9g, sum "
                               "%.9Lg … %.9Lg (%ld lobes)\n",
                               acos(fabs(i[2])) * 180 / M_PI, res, map, h, a, b, got, lo, hi, nin);
                    st->bad++;
                }
                double r = (double)(ex / tol);
                st->worst = r > st->worst ? r : st->worst;
            }
    }
    gn_ip_qset_free(&q[0]);
    gn_ip_qset_free(&q[1]);
    free(tab);
}

int main(void)
{
    gn_fit_data d;
    gn_walter_params p;
    gn_walter m;
    gn_interp *ip = tu_build_set("walter-iso", &d, &p, &m);
    if (ip) {
        gn_bsdf_src src;
        gn_interp_src(ip, 0, &src);
        /* θi on the front (z > 0) and the back (z < 0: no data there, the tables all 0) */
        static const double ths[] = {0, 20, 45, 70, 85, -30, -65};
        static const int ress[] = {40, 56};
        static const int maps[] = {GN_TAB_PROJECTED, GN_TAB_EA_REFL};
        stats st = {0};
        for (size_t t = 0; t < sizeof ths / sizeof *ths; t++)
            for (int r = 0; r < 2; r++)
                for (int k = 0; k < 2; k++) {
                    double th = fabs(ths[t]) * M_PI / 180;
                    double i[3] = {sin(th), 0, (ths[t] < 0 ? -1 : 1) * cos(th)};
                    one(ip, &src, i, ress[r], maps[k], &st);
                }
        printf("%ld cells, %ld lit, %ld capped past the data's edge; %ld lobe terms at their cap's "
               "edge; %ld outside the direct sum's bounds (worst %.3g of the tolerance)\n",
               st.cells, st.lit, st.capped, st.edge, st.bad, st.worst);
        CHECK(st.lit > st.cells / 4); /* the tables are not empty */
        CHECK(st.capped > 1000);      /* the cap was exercised: cells where it binds */
        CHECK_MSG(st.bad == 0, "%ld cells differ from the direct sum", st.bad);
        gn_interp_free(ip);
    }
    gn_fit_data_free(&d);
    return check_done("test_t3s2_splat");
}
