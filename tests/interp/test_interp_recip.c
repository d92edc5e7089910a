/* test_interp_recip.c — reciprocity of the interpolant's reflection (issue 10 §1): an
 * isotropic Walter material (GGX α 0.1 + Lambert, with transmission) sampled by
 * gn_fit_synth at four incidences, 1 % noise. Checked:
 *  - gn_interp_eval(i, o) and (o, i) bitwise equal for random reflection pairs, on the
 *    slice source (gn_interp_src) and on the slice cache (post/srccache.c, its eval and
 *    its slices);
 *  - against the reference model (tests/bsdf/bsdf_ref.h, independent of interp/): with i
 *    at a measured incidence, the worse ("reversed") order of the as-built interpolation
 *    f̂(o, i) has a far larger error than f̂(i, o); the reciprocal value g is a convex
 *    combination of the two, so pointwise |g − f| ≤ max(|f̂(i,o) − f|, |f̂(o,i) − f|) and
 *    its relative RMS is at most √(rel_io² + rel_oi²) (the derived bound); it must also
 *    beat the reversed order as built, and stay within 1.25× of the as-built order;
 *  - transmission is left as measured (eval equals the forward interpolation, bitwise);
 *  - gn_interp_src_table (lobes scattered onto Shirley–Chiu cells) against the forward
 *    interpolation at the cell centres, and the cache's lookups against the model. */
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

/* As gn_interp_eval normalises its arguments (the same operations, so the same bits). */
static void unit3(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    v[0] /= n;
    v[1] /= n;
    v[2] /= n;
}

static int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

int main(void)
{
    gn_walter_params p = {
        GN_MODEL_WALTER, 0.05, 0.6, 0.04, 0.1, 0.1, 0.1, 0.3, 0.04, 0.2, 1, 1.5, 0};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    const double th[] = {0, 20, 40, 60};
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_synth_spec sp = {th, NULL, 4, 4000, 2000, 15, 3, 88, 0.01, 0, 0, 21};
    CHECK(gn_fit_synth(&d, &m, &sp, &e) == 0 && gn_fit_data_weights(&d, 8, &e) == 0);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    gn_interp *ip = NULL;
    int rc = gn_interp_build(&d, &o, &ip, NULL, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return check_done("test_interp_recip");
    CHECK(gn_interp_symmetry(ip) == GN_SYM_ISO);
    uint64_t s = 99;

    /* bitwise reciprocity of gn_interp_eval; transmission untouched */
    int bad = 0, tbad = 0, nonzero = 0;
    for (int k = 0; k < 400; k++) {
        double i[3], v[3], t[3];
        rand_dir(&s, 0.05, 0, i);
        rand_dir(&s, 0.05, 0, v);
        rand_dir(&s, 0.05, 1, t);
        double a = gn_interp_eval(ip, i, v), b = gn_interp_eval(ip, v, i);
        bad += !same_bits(a, b);
        nonzero += a > 0;
        double tv = gn_interp_eval(ip, i, t);
        unit3(i);
        unit3(t);
        tbad += !same_bits(tv, gn_ip_eval_fwd(ip, i, t));
    }
    CHECK_MSG(bad == 0, "%d of 400 reflection pairs differ between the argument orders", bad);
    CHECK(nonzero > 390);
    CHECK_MSG(tbad == 0, "%d transmission values differ from the forward interpolation", tbad);

    /* accuracy in both orders at the measured incidences against the reference model */
    tu_err efw = {0}, erv = {0}, erc = {0};
    double se_max = 0, sy = 0;
    for (int k = 0; k < 4; k++)
        for (int j = 0; j < 500; j++) {
            double i[3], v[3];
            gn_dir_from_pab(th[k], 30.0 * k, i);
            if (j & 1) { /* near the mirror peak */
                double mr[3] = {-i[0], -i[1], i[2]}, q[3];
                rand_dir(&s, cos(15 * M_PI / 180), 0, q);
                /* q about +z, turned onto the mirror direction */
                double R[9];
                double z[3] = {0, 0, 1};
                double ax[3] = {z[1] * mr[2] - z[2] * mr[1], z[2] * mr[0] - z[0] * mr[2], 0};
                double sn = hypot(ax[0], ax[1]), cs = mr[2];
                if (sn < 1e-12) {
                    memcpy(v, q, sizeof v);
                } else {
                    ax[0] /= sn, ax[1] /= sn;
                    double c1 = 1 - cs;
                    R[0] = cs + ax[0] * ax[0] * c1, R[1] = ax[0] * ax[1] * c1, R[2] = ax[1] * sn;
                    R[3] = ax[1] * ax[0] * c1, R[4] = cs + ax[1] * ax[1] * c1, R[5] = -ax[0] * sn;
                    R[6] = -ax[1] * sn, R[7] = ax[0] * sn, R[8] = cs;
                    for (int r = 0; r < 3; r++)
                        v[r] = R[3 * r] * q[0] + R[3 * r + 1] * q[1] + R[3 * r + 2] * q[2];
                }
                if (v[2] < 0.02)
                    continue;
            } else {
                rand_dir(&s, cos(85 * M_PI / 180), 0, v);
            }
            double f = (double)ref_f(&p, i, v);
            double a = gn_ip_eval_fwd(ip, i, v), b = gn_ip_eval_fwd(ip, v, i);
            double g = gn_interp_eval(ip, i, v);
            tu_add(&efw, a, f);
            tu_add(&erv, b, f);
            tu_add(&erc, g, f);
            double ea = fabs(a - f), eb = fabs(b - f), eg = fabs(g - f);
            /* convex combination: never outside the two estimates (to rounding) */
            if (eg > fmax(ea, eb) * (1 + 1e-12) + 1e-15)
                se_max += 1;
            sy += f * f;
        }
    double rf = tu_rel(&efw), rr = tu_rel(&erv), rg = tu_rel(&erc);
    printf("R rel-RMS at measured incidences: as built %.4f, reversed %.4f, reciprocal %.4f\n", rf,
           rr, rg);
    CHECK_MSG(se_max == 0, "%g values outside their two estimates", se_max);
    CHECK_MSG(rg <= sqrt(rf * rf + rr * rr), "reciprocal %.4f above the bound %.4f", rg,
              sqrt(rf * rf + rr * rr));
    CHECK_MSG(rr > 1.5 * rf, "the reversed order is expected far worse: %.4f vs %.4f", rr, rf);
    CHECK_MSG(rg < 0.75 * rr, "reciprocal %.4f does not help the worse order %.4f", rg, rr);
    CHECK_MSG(rg < 1.25 * rf, "reciprocal %.4f lost against the as-built order %.4f", rg, rf);
    CHECK(rf < 0.2);

    /* the slice source: bitwise reciprocal, close to eval */
    gn_bsdf_src src;
    gn_interp_src(ip, 90, &src);
    CHECK(src.slice_new && src.slice_eval);
    bad = 0;
    tu_err esl = {0};
    for (int k = 0; k < 60; k++) {
        double i[3], v[3];
        rand_dir(&s, 0.1, 0, i);
        rand_dir(&s, 0.1, 0, v);
        void *a = src.slice_new(src.ctx, i), *b = src.slice_new(src.ctx, v);
        CHECK(a && b);
        if (!a || !b)
            break;
        double fa = src.slice_eval(a, v), fb = src.slice_eval(b, i);
        bad += !same_bits(fa, fb);
        tu_add(&esl, fa, src.eval(src.ctx, i, v));
        src.slice_free(a);
        src.slice_free(b);
    }
    CHECK_MSG(bad == 0, "slice source: %d of 60 pairs differ between the orders", bad);
    CHECK_MSG(tu_rel(&esl) < 0.02, "slice source vs eval rel %.4f (0.5° node blend)", tu_rel(&esl));

    /* gn_interp_src_table against the forward interpolation at cell centres: each lobe
     * is splatted down to 1e-4 of its peak (the interpolation cuts at 5.5σ, e^−15), in
     * float — so in DSF units (BSDF·|cos θo|) a cell may lose a few 1e-4 of the DSF's
     * peak, and carries float rounding on top */
    {
        int res = 32;
        float *tab = malloc(2 * (size_t)res * res * sizeof *tab);
        double t = 30 * M_PI / 180, i[3] = {sin(t), 0, cos(t)};
        CHECK(tab && gn_interp_src_table(&src, i, res, tab) == 0);
        double peak = 0, dpeak = 0, worst = 0, worst_rel = 0;
        for (int pass = 0; pass < 2; pass++)
            for (int h = 0; tab && h < 2; h++)
                for (int a = 0; a < res; a++)
                    for (int b = 0; b < res; b++) {
                        double dk[2];
                        gn_sc_square_to_disk((a + 0.5) / res, (b + 0.5) / res, dk);
                        double z = sqrt(fmax(0, 1 - dk[0] * dk[0] - dk[1] * dk[1]));
                        double ov[3] = {dk[0], dk[1], h ? -z : z};
                        /* src's frame is pab turned by 90°: v_pab = Rz(−90°)·v_src */
                        double ip3[3] = {i[1], -i[0], i[2]}, op3[3] = {ov[1], -ov[0], ov[2]};
                        double ref = gn_ip_eval_fwd(ip, ip3, op3);
                        double got = tab[((size_t)h * res + a) * res + b];
                        if (pass == 0) {
                            peak = fmax(peak, ref);
                            dpeak = fmax(dpeak, ref * z);
                            continue;
                        }
                        /* the DSF's error beyond float rounding, against its peak */
                        double ex = fabs(got - ref) * z - 2e-6 * fabs(ref) * z;
                        worst = fmax(worst, ex / dpeak);
                        if (ref * z > 1e-2 * dpeak) /* where the DSF matters: relative */
                            worst_rel = fmax(worst_rel, fabs(got - ref) / ref);
                    }
        printf("table vs forward: worst DSF error %.3g of its peak, %.3g relative where "
               "above 1%% of the peak\n",
               worst, worst_rel);
        CHECK_MSG(worst < 2e-4, "table vs forward interpolation: DSF error %.3g of its peak",
                  worst);
        CHECK_MSG(worst_rel < 5e-3, "table vs forward interpolation: relative %.3g", worst_rel);
        CHECK(peak > 1);
        gn_bsdf_src other = src;
        other.slice_eval = NULL;
        CHECK(gn_interp_src_table(&other, i, res, tab) == GN_EINVAL);
        free(tab);
    }

    /* the slice cache: bitwise reciprocal in eval and slices; close to the model */
    gn_src_cache *c = NULL;
    rc = gn_src_cache_new(&src, 1.0, 128, 1u, 2, &c, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (!rc) {
        gn_bsdf_src cs;
        gn_src_cache_src(c, &cs);
        int cb = 0, sb = 0;
        for (int k = 0; k < 2000; k++) {
            double i[3], v[3];
            rand_dir(&s, 0.05, 0, i);
            rand_dir(&s, 0.05, 0, v);
            double a = cs.eval(cs.ctx, i, v), b = cs.eval(cs.ctx, v, i);
            cb += !same_bits(a, b);
            if (k < 100) {
                void *sa = cs.slice_new(cs.ctx, i);
                sb += !sa || !same_bits(cs.slice_eval(sa, v), b);
                cs.slice_free(sa);
            }
        }
        CHECK_MSG(cb == 0, "cache eval: %d of 2000 pairs differ between the orders", cb);
        CHECK_MSG(sb == 0, "cache slices: %d of 100 differ from the reversed eval", sb);
        /* against the model at the measured incidences (both orders are one value) */
        tu_err ec = {0};
        for (int k = 0; k < 4; k++)
            for (int j = 0; j < 500; j++) {
                double i[3], v[3];
                gn_dir_from_pab(th[k], 0, i);
                rand_dir(&s, cos(85 * M_PI / 180), 0, v);
                double ir[3] = {-i[1], i[0], i[2]}, vr[3] = {-v[1], v[0], v[2]}; /* src frame */
                tu_add(&ec, cs.eval(cs.ctx, ir, vr), (double)ref_f(&p, i, v));
            }
        printf("cache R rel-RMS %.4f\n", tu_rel(&ec));
        CHECK_MSG(tu_rel(&ec) < 0.25, "cache rel %.4f", tu_rel(&ec));
        gn_src_cache_free(c);
    }
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_interp_recip");
}
