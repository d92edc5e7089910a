/* test_srccache.c — the slice cache of an isotropic interpolant (post/srccache.c) and the
 * two-resolution tables behind it (gn_interp_src_table, interp/src.c): an isotropic Walter
 * material with a narrow GGX lobe (α 0.08, as walter-iso) over a wide one (α 0.5) and
 * Lambert, with transmission, sampled by gn_fit_synth at four incidences. Checked against
 * the interpolant's own direct evaluation (gn_ip_eval_fwd, gn_interp_eval — a different
 * code path: lobe sums at the exact direction, no table):
 *  - tables at 256² (wide lobes on the 64² coarse table, narrow ones on the fine one) at
 *    θi 0, 35 and 72° against the forward interpolation at every third cell centre: the
 *    DSF's error within 2e-4 of its peak (test_interp_recip's bound for the single table;
 *    measured 1.7e-4), relative error within 2 % where the DSF is above 1 % of its peak
 *    (measured 1.2 %, in a wide transmitted lobe's tail at θo 60° where the coarse table's
 *    bilinear read is steep; the single 256² table measured 1e-4 and 0.1 % here);
 *  - the cache's lookup position (one-atan disk → square): transmission is the forward
 *    table alone, so at a node θi and o at a cell centre the cache returns that cell's
 *    value (to 1e-5 relative: the bilinear weights at an exact centre are 1, 0);
 *  - the cache against gn_interp_eval at random reflection and transmission pairs:
 *    relative RMS within 0.025 (R) and 0.01 (T) — measured 0.0190 and 0.0052, as the
 *    single table's 0.0190 and 0.0052 — and bitwise reciprocal reflection;
 *  - the slice path (cache_slice_eval, as the tree builder reads) bitwise equal to eval,
 *    and at normal incidence (no azimuth of its own: the lookups' pole case) reciprocal
 *    bit for bit and within 0.025 of the interpolant. */
#include "check.h"
#include "interp_tu.h"
#include "post.h"

#include <string.h>

/* The as-built (not symmetrised) interpolation, interp/internal.h; unit vectors. */
double gn_ip_eval_fwd(const gn_interp *ip, const double iu[3], const double ou[3]);

static void rand_dir(uint64_t *s, double zmin, int side, double v[3])
{
    double z = zmin + (1 - zmin) * tu_u01(s), ph = 2 * M_PI * tu_u01(s);
    v[0] = sqrt(1 - z * z) * cos(ph);
    v[1] = sqrt(1 - z * z) * sin(ph);
    v[2] = side ? -z : z;
}

/* src's frame (gn_interp_src at 90°) → the interpolant's: v_pab = Rz(−90°)·v_src */
static void to_pab(const double v[3], double o[3])
{
    o[0] = v[1], o[1] = -v[0], o[2] = v[2];
}

int main(void)
{
    gn_walter_params p = {
        GN_MODEL_WALTER, 0.02, 0.9, 0.04, 0.08, 0.08, 0.08, 0.5, 0.04, 0.3, 1, 1.5, 0};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    const double th[] = {0, 20, 40, 60};
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_synth_spec sp = {th, NULL, 4, 4000, 2000, 15, 3, 88, 0.01, 0, 0, 23};
    CHECK(gn_fit_synth(&d, &m, &sp, &e) == 0 && gn_fit_data_weights(&d, 8, &e) == 0);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    gn_interp *ip = NULL;
    int rc = gn_interp_build(&d, &o, &ip, NULL, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return check_done("test_srccache");
    CHECK(gn_interp_symmetry(ip) == GN_SYM_ISO);
    gn_bsdf_src src;
    gn_interp_src(ip, 90, &src);
    uint64_t s = 7;

    /* the two-resolution table against the forward interpolation at the cell centres */
    const int res = 256;
    float *tab = malloc(2 * (size_t)res * res * sizeof *tab);
    CHECK(tab != NULL);
    /* the equal-area layout's cells hold equal solid angles: the share of cell centres
     * within θ of the pole is 1 − cos θ (the projected layout's would be sin² θ) */
    for (int map = 0; map < 2; map++) {
        int in40 = 0, in60 = 0;
        for (int a = 0; a < res; a++)
            for (int b = 0; b < res; b++) {
                double d[3];
                gn_interp_table_cell(map, res, a, b, d);
                CHECK(fabs(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - 1) < 1e-12);
                in40 += d[2] >= cos(40 * M_PI / 180);
                in60 += d[2] >= cos(60 * M_PI / 180);
            }
        double f40 = in40 / (double)(res * res), f60 = in60 / (double)(res * res);
        double w40 = map ? 1 - cos(40 * M_PI / 180) : pow(sin(40 * M_PI / 180), 2);
        double w60 = map ? 1 - cos(60 * M_PI / 180) : pow(sin(60 * M_PI / 180), 2);
        printf("layout %d: cells within 40° %.4f (want %.4f), within 60° %.4f (want %.4f)\n", map,
               f40, w40, f60, w60);
        CHECK(fabs(f40 - w40) < 0.01 && fabs(f60 - w60) < 0.01);
    }
    const double tabth[] = {0, 35, 72};
    for (int q = 0; tab && q < 6; q++) {
        int map = q / 3; /* GN_TAB_PROJECTED, then GN_TAB_EQUAL_AREA (the cache's) */
        double t = tabth[q % 3] * M_PI / 180, i[3] = {sin(t), 0, cos(t)}, ip3[3];
        to_pab(i, ip3);
        CHECK(gn_interp_src_table_map(&src, i, res, map, tab) == 0);
        double dpeak = 0, worst = 0, worst_rel = 0;
        int wa = -1, wb = -1, wh = -1;
        for (int pass = 0; pass < 2; pass++)
            for (int h = 0; h < 2; h++)
                for (int a = 1; a < res; a += 3) /* every third cell: 85² a hemisphere */
                    for (int b = 2; b < res; b += 3) {
                        double dk[3];
                        gn_interp_table_cell(map, res, a, b, dk);
                        double z = dk[2];
                        double ov[3] = {dk[0], dk[1], h ? -z : z}, op3[3];
                        to_pab(ov, op3);
                        double ref = gn_ip_eval_fwd(ip, ip3, op3);
                        if (pass == 0) {
                            dpeak = fmax(dpeak, ref * z);
                            continue;
                        }
                        double got = tab[((size_t)h * res + a) * res + b];
                        worst = fmax(worst, fabs(got - ref) * z / dpeak);
                        if (ref * z > 1e-2 * dpeak && fabs(got - ref) / ref > worst_rel) {
                            worst_rel = fabs(got - ref) / ref;
                            wa = a, wb = b, wh = h;
                        }
                    }
        printf("θi %2.0f° layout %d: table 256² vs forward: DSF error %.3g of its peak, %.3g "
               "relative above 1%% of the peak\n",
               tabth[q % 3], map, worst, worst_rel);
        printf("  (the worst relative at hemisphere %d, cell %d, %d)\n", wh, wa, wb);
        CHECK_MSG(worst < 2e-4, "θi %g: DSF error %.3g of its peak", tabth[q % 3], worst);
        CHECK_MSG(worst_rel < 0.02, "θi %g: relative error %.3g", tabth[q % 3], worst_rel);
        CHECK(dpeak > 0.1);
    }

    gn_src_cache *c = NULL;
    rc = gn_src_cache_new(&src, 1.0, res, 3u, 2, &c, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (!rc && tab) {
        gn_bsdf_src cs;
        gn_src_cache_src(c, &cs);
        /* the lookup position: transmission at a node is the node's table at cell centres */
        double t = 40 * M_PI / 180, i[3] = {sin(t), 0, cos(t)}, wpos = 0;
        CHECK(gn_interp_src_table_map(&src, i, res, GN_TAB_EA_REFL, tab) == 0);
        int nz = 0;
        for (int k = 0; k < 3000; k++) {
            int a = 1 + (int)(tu_u01(&s) * (res - 2)), b = 1 + (int)(tu_u01(&s) * (res - 2));
            double dk[3];
            gn_interp_table_cell(GN_TAB_PROJECTED, res, a, b, dk); /* T: the projected side */
            double z = dk[2];
            if (z < 0.05)
                continue;
            double ov[3] = {dk[0], dk[1], -z};
            double want = tab[((size_t)res + a) * res + b], got = cs.eval(cs.ctx, i, ov);
            if (want > 1e-3) {
                nz++;
                wpos = fmax(wpos, fabs(got - want) / want);
            }
        }
        printf("cache lookups at cell centres: worst relative %.3g over %d cells\n", wpos, nz);
        CHECK(nz > 1000);
        CHECK_MSG(wpos < 1e-5, "cache lookup vs its table's cell: %.3g", wpos);

        /* against the interpolant at random pairs; reflection bitwise reciprocal */
        tu_err er = {0}, et = {0};
        int bad = 0;
        for (int k = 0; k < 4000; k++) {
            double a[3], v[3], w[3], ap[3], vp[3], wp[3];
            rand_dir(&s, 0.1, 0, a);
            rand_dir(&s, 0.1, 0, v);
            rand_dir(&s, 0.1, 1, w);
            to_pab(a, ap), to_pab(v, vp), to_pab(w, wp);
            double f = cs.eval(cs.ctx, a, v), g = cs.eval(cs.ctx, v, a);
            bad += memcmp(&f, &g, sizeof f) != 0;
            tu_add(&er, f, gn_interp_eval(ip, ap, vp));
            tu_add(&et, cs.eval(cs.ctx, a, w), gn_interp_eval(ip, ap, wp));
        }
        printf("cache vs interpolant: R rel-RMS %.4f, T rel-RMS %.4f\n", tu_rel(&er), tu_rel(&et));

        /* the slice path (as the tree builder reads it) bitwise equal to eval, and at the
         * pole (normal incidence or exitance: no azimuth of its own) reciprocal and close
         * to the interpolant */
        int bad_sl = 0, bad_pole = 0, nsl = 0;
        tu_err ep = {0};
        for (int k = 0; k < 300; k++) {
            double a[3], v[3], w[3];
            rand_dir(&s, 0.1, 0, a);
            if (k < 20)
                a[0] = a[1] = 0, a[2] = 1; /* the pole */
            void *sl = cs.slice_new(cs.ctx, a);
            CHECK(sl != NULL);
            if (!sl)
                break;
            for (int m = 0; m < 8; m++) {
                rand_dir(&s, 0.1, 0, v);
                rand_dir(&s, 0.1, 1, w);
                double f1 = cs.slice_eval(sl, v), f2 = cs.eval(cs.ctx, a, v);
                double g1 = cs.slice_eval(sl, w), g2 = cs.eval(cs.ctx, a, w);
                bad_sl += memcmp(&f1, &f2, sizeof f1) != 0 || memcmp(&g1, &g2, sizeof g1) != 0;
                nsl += 2;
                if (k < 20) {
                    double r = cs.eval(cs.ctx, v, a), ap[3], vp[3];
                    bad_pole += memcmp(&r, &f2, sizeof r) != 0;
                    to_pab(a, ap), to_pab(v, vp);
                    tu_add(&ep, f2, gn_interp_eval(ip, ap, vp));
                }
            }
            cs.slice_free(sl);
        }
        printf("slice path: %d of %d values differ from eval; at the pole R rel-RMS %.4f\n", bad_sl,
               nsl, tu_rel(&ep));
        CHECK_MSG(bad_sl == 0, "%d slice values differ from eval", bad_sl);
        CHECK_MSG(bad_pole == 0, "%d pole pairs differ between the orders", bad_pole);
        CHECK_MSG(tu_rel(&ep) < 0.025, "cache R at the pole vs interpolant %.4f", tu_rel(&ep));
        CHECK_MSG(bad == 0, "%d of 4000 reflection pairs differ between the orders", bad);
        CHECK_MSG(tu_rel(&er) < 0.025, "cache R vs interpolant %.4f", tu_rel(&er));
        CHECK_MSG(tu_rel(&et) < 0.01, "cache T vs interpolant %.4f", tu_rel(&et));
        gn_src_cache_free(c);
    }
    free(tab);
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_srccache");
}
