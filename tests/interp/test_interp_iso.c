/* test_interp_iso.c — the interpolant of the walter-iso set (6 incidences × R, T from
 * gen_mountain) against independent references: held-out rel RMS on truth.txt (the
 * long-double reference at held-out directions), the reference model at incidences that
 * were not measured, directional albedo against gn_walter_albedo's quadrature, the slice
 * fast path against eval, and the file: save → load gives identical values, a truncated
 * or corrupted file a clear error naming file:offset. */
#include "check.h"
#include "interp_tu.h"

#include <unistd.h>

int main(void)
{
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(fd_load_set(&d, "walter-iso", &e) == 0, "%s", e.msg);
    CHECK(gn_fit_data_weights(&d, 8, &e) == 0);
    gn_walter_params p;
    CHECK(fd_truth("walter-iso", &p) == 0);
    gn_walter m;
    CHECK(gn_walter_init(&m, &p, &e) == 0);

    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    gn_interp *ip = NULL;
    gn_interp_stats st;
    int rc = gn_interp_build(&d, &o, &ip, &st, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return check_done("test_interp_iso");
    fprintf(stderr, "build %.2f s (lobes %.2f plans %.2f), %zu lobes, fit rel %.4f\n", st.seconds,
            st.seconds_lobes, st.seconds_plans, st.nlobes, st.fit_rel_rms);
    CHECK(st.symmetry == GN_SYM_ISO && st.nincident == 6 && st.synthesized_normal == 0);
    CHECK(st.nvertices == 6 && st.nedges == 5 && st.ntriangles == 0);
    CHECK_NEAR(st.theta_i_max_deg, 75, 0, 1e-9);
    int extrap = 0;
    for (int k = 0; k < st.nnotes; k++)
        extrap |= strstr(st.notes[k], "extrapolated") != NULL;
    CHECK(extrap);
    int filled = 0; /* normal incidence: the mirror peak in the detector's shadow */
    for (int k = 0; k < st.nnotes; k++)
        filled |= strstr(st.notes[k], "shadow") != NULL;
    CHECK(filled);
    CHECK(gn_interp_parts(ip) == ((1u << GN_PART_RF) | (1u << GN_PART_TF)));

    /* held-out truth at the measured incidences */
    tu_err r = {0}, t = {0};
    CHECK(tu_truth(ip, "walter-iso", &r, &t) == 6000);
    fprintf(stderr, "truth: R rel %.4f log %.4f | T rel %.4f log %.4f\n", tu_rel(&r), tu_log(&r),
            tu_rel(&t), tu_log(&t));
    CHECK(tu_rel(&r) <= 0.10);
    CHECK(tu_rel(&t) <= 0.10);

    /* incidences that were not measured, against the reference model */
    tu_err ur = {0}, ut = {0};
    uint64_t s = 99;
    const double th[] = {7.5, 22.5, 37.5, 52.5, 67.5};
    for (int k = 0; k < 5; k++)
        tu_model(ip, &p, th[k], 25.0 * k, 800, 2, &s, &ur, &ut);
    fprintf(stderr, "unmeasured: R rel %.4f log %.4f | T rel %.4f log %.4f\n", tu_rel(&ur),
            tu_log(&ur), tu_rel(&ut), tu_log(&ut));
    CHECK(tu_rel(&ur) <= 0.12);
    CHECK(tu_rel(&ut) <= 0.10);

    /* directional albedo at the measured incidences against the quadrature of the truth */
    for (double ti = 0; ti <= 75; ti += 15) {
        double i[3], R, T, Rm, Tm;
        gn_dir_from_pab(ti, 0, i);
        gn_interp_albedo(ip, i, &R, &T);
        CHECK(gn_walter_albedo(&m, i, 64, &Rm, &Tm) == 0);
        fprintf(stderr, "albedo θi %4.1f: R %.4f / %.4f  T %.4f / %.4f\n", ti, R, Rm, T, Tm);
        /* 75°: part of the lobe's energy lies beyond the scans' θo 85° */
        CHECK_NEAR(R, Rm, ti == 75 ? 0.03 : 0.02, 0);
        CHECK_NEAR(T, Tm, 0.02, 0);
    }

    /* the slice fast path equals eval (same lobes, bucketed) for transmission; reflection
     * (reciprocal) reads both orders from slices at 0.5° nodes blended linearly */
    {
        gn_bsdf_src src;
        gn_interp_src(ip, 90, &src);
        CHECK(src.eval && src.slice_new && src.slice_eval && src.slice_free);
        double worst = 0, worst_r = 0;
        for (int k = 0; k < 6; k++) {
            double i[3];
            gn_dir_from_pab(5 + 14.0 * k, 30.0 * k, i);
            void *sl = src.slice_new(src.ctx, i);
            CHECK(sl != NULL);
            for (int j = 0; j < 400 && sl; j++) {
                double z = 2 * tu_u01(&s) - 1, ph = 2 * M_PI * tu_u01(&s);
                double ov[3] = {sqrt(1 - z * z) * cos(ph), sqrt(1 - z * z) * sin(ph), z};
                double a = src.slice_eval(sl, ov), b = src.eval(src.ctx, i, ov);
                double r = fabs(a - b) / (fabs(b) + 1e-9);
                if (ov[2] * i[2] > 0)
                    worst_r = fmax(worst_r, r);
                else
                    worst = fmax(worst, r);
            }
            src.slice_free(sl);
        }
        CHECK_MSG(worst < 1e-9, "slice vs eval, transmission %g", worst);
        CHECK_MSG(worst_r < 0.03, "slice vs eval, reflection %g", worst_r);
        /* the rotation: src's frame is the pab-opto frame turned by 90° about z */
        double i[3], ov[3], ir[3], orr[3];
        gn_dir_from_pab(40, 10, i);
        gn_dir_from_pab(40, 190, ov);
        gn_dir_pab_to_radiance(i, 0, ir);
        gn_dir_pab_to_radiance(ov, 0, orr);
        CHECK_NEAR(src.eval(src.ctx, ir, orr), gn_interp_eval(ip, i, ov), 1e-12, 0);
    }

    /* save → load → identical values; truncated and corrupted files refused clearly */
    {
        char path[256], bad[256];
        snprintf(path, sizeof path, "test_interp_iso_%d.bin", (int)getpid());
        snprintf(bad, sizeof bad, "test_interp_iso_%d_bad.bin", (int)getpid());
        CHECK(gn_interp_save(ip, path, &e) == 0);
        gn_interp *lp = NULL;
        CHECK_MSG(gn_interp_load(path, &lp, &e) == 0, "%s", e.msg);
        if (lp) {
            int same = 1;
            for (int k = 0; k < 300; k++) {
                double i[3], ov[3];
                gn_dir_from_pab(85 * tu_u01(&s), 360 * tu_u01(&s), i);
                gn_dir_from_pab(180 * tu_u01(&s), 360 * tu_u01(&s), ov);
                same &= gn_interp_eval(ip, i, ov) == gn_interp_eval(lp, i, ov);
            }
            CHECK(same);
            double i[3], R1, T1, R2, T2;
            gn_dir_from_pab(50, 0, i);
            gn_interp_albedo(ip, i, &R1, &T1);
            gn_interp_albedo(lp, i, &R2, &T2);
            CHECK(R1 == R2 && T1 == T2);
            CHECK(gn_interp_symmetry(lp) == GN_SYM_ISO &&
                  gn_interp_parts(lp) == gn_interp_parts(ip));
            gn_interp_free(lp);
        }
        FILE *f = fopen(path, "rb");
        fseek(f, 0, SEEK_END);
        long n = ftell(f);
        fseek(f, 0, SEEK_SET);
        unsigned char *b = malloc((size_t)n);
        CHECK(fread(b, 1, (size_t)n, f) == (size_t)n);
        fclose(f);
        /* truncated */
        f = fopen(bad, "wb");
        fwrite(b, 1, (size_t)n / 2, f);
        fclose(f);
        gn_err_clear(&e);
        CHECK(gn_interp_load(bad, &lp, &e) == GN_EFORMAT && lp == NULL);
        CHECK_MSG(strstr(e.msg, bad) && strstr(e.msg, ":"), "%s", e.msg);
        fprintf(stderr, "truncated: %s\n", e.msg);
        /* one byte flipped in the middle */
        b[n / 3] ^= 0x40;
        f = fopen(bad, "wb");
        fwrite(b, 1, (size_t)n, f);
        fclose(f);
        gn_err_clear(&e);
        CHECK(gn_interp_load(bad, &lp, &e) == GN_EFORMAT && lp == NULL);
        CHECK_MSG(strstr(e.msg, "checksum"), "%s", e.msg);
        fprintf(stderr, "corrupted: %s\n", e.msg);
        /* wrong magic, other version */
        b[n / 3] ^= 0x40;
        b[0] = 'X';
        f = fopen(bad, "wb");
        fwrite(b, 1, (size_t)n, f);
        fclose(f);
        gn_err_clear(&e);
        CHECK(gn_interp_load(bad, &lp, &e) == GN_EFORMAT && strstr(e.msg, "magic"));
        b[0] = 'G';
        b[8] = 99;
        f = fopen(bad, "wb");
        fwrite(b, 1, (size_t)n, f);
        fclose(f);
        gn_err_clear(&e);
        CHECK(gn_interp_load(bad, &lp, &e) == GN_EFORMAT && strstr(e.msg, "version"));
        gn_err_clear(&e);
        CHECK(gn_interp_load("/nonexistent/x.bin", &lp, &e) != 0 && e.msg[0]);
        free(b);
        unlink(path);
        unlink(bad);
    }
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_interp_iso");
}
