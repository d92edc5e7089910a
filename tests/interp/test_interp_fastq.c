/* test_interp_fastq.c — the fast triangle path of the anisotropic query (interp/query.c
 * tri_lobes: the cull before the second slerp, the polynomial slerp, the visible fraction
 * without erfc away from the horizon) against the exact path it replaced, kept as
 * gn_ip_query_ref / gn_ip_eval_fwd_ref, on a synthetic anisotropic set (anisotropic GGX
 * α 0.05 × 0.2; incidences at the pole, a ring of 6 at 20° and 3 at 40°, forced
 * anisotropic): random pairs inside and outside the mesh within 1e-6 of the value + 1e-7
 * of the largest value; the slices' lobe sets (every lobe kept, o not given) with the same
 * lobes, amplitudes and visible energy; slice_eval against gn_interp_eval; reflection
 * still bitwise reciprocal. */
#include "check.h"
#include "internal.h"
#include "interp_tu.h"

static void rnd_dir(uint64_t *s, double thmax_deg, int side, double v[3])
{
    double zmin = cos(thmax_deg * M_PI / 180);
    double z = zmin + (1 - zmin) * tu_u01(s), ph = 2 * M_PI * tu_u01(s), r = sqrt(1 - z * z);
    v[0] = r * cos(ph);
    v[1] = r * sin(ph);
    v[2] = side ? -z : z;
}

int main(void)
{
    gn_walter_params p = {GN_MODEL_ANISO, 0.05, 0.5, 0.04, 0.1, 0.05, 0.2, 0.3,
                          0.04,           0.15, 1,   1.5,  0};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    const double th[] = {0, 20, 20, 20, 20, 20, 20, 40, 40, 40};
    const double ph[] = {0, 0, 60, 120, 180, 240, 300, 30, 150, 270};
    gn_fit_data d;
    gn_fit_data_init(&d);
    CHECK_MSG(tu_synth(&d, &m, th, ph, 10, 2500, 1200, &e) == 0, "%s", e.msg);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    o.symmetry = GN_SYM_ANISO;
    gn_interp *ip = NULL;
    gn_interp_stats st;
    int rc = gn_interp_build(&d, &o, &ip, &st, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return check_done("test_interp_fastq");
    fprintf(stderr, "build %.2f s, %zu lobes, T %zu\n", st.seconds, st.nlobes, st.ntriangles);
    CHECK(st.ntriangles > 0 && !ip->side[0].iso);

    /* random pairs: i up to 60° (inside the mesh up to ~40°, extrapolated beyond), o on
     * both sides; the reference values first, for the peak */
    enum { N = 3000 };
    static double I[N][3], O[N][3], ref[N];
    uint64_t s = 11;
    double peak = 0;
    int inside = 0, nz = 0;
    for (int k = 0; k < N; k++) {
        rnd_dir(&s, 60, 0, I[k]);
        rnd_dir(&s, 88, k % 3 == 0, O[k]);
        ref[k] = gn_ip_eval_fwd_ref(ip, I[k], O[k]);
        peak = fmax(peak, ref[k]);
        inside += I[k][2] > cos(38 * M_PI / 180);
    }
    double worst = 0;
    for (int k = 0; k < N; k++) {
        double f = gn_ip_eval_fwd(ip, I[k], O[k]), tol = 1e-6 * fabs(ref[k]) + 1e-7 * peak;
        nz += ref[k] > 1e-3 * peak;
        worst = fmax(worst, fabs(f - ref[k]) / (fabs(ref[k]) + 1e-300));
        CHECK_MSG(fabs(f - ref[k]) <= tol, "pair %d: %.17g vs ref %.17g", k, f, ref[k]);
    }
    fprintf(stderr,
            "%d pairs (%d inside the mesh's inner ring, %d above 1e-3 of the peak "
            "%.4g): worst relative difference %.3g\n",
            N, inside, nz, peak, worst);
    CHECK(inside > N / 3 && nz > N / 4);

    /* the full lobe sets (o not given): the same lobes, the same visible energy */
    for (int k = 0; k < 40; k++) {
        double i[3], ii[3];
        rnd_dir(&s, 38, 0, i);
        int side = gn_ip_map(ip, i, NULL, ii, NULL);
        for (int part = 0; part < 2; part++) {
            if (!(ip->side[side].parts & (1 << part)))
                continue;
            ip_qset a = {0}, b = {0};
            CHECK(gn_ip_query(&ip->side[side], ii, part, NULL, &a) == 0);
            CHECK(gn_ip_query_ref(&ip->side[side], ii, part, NULL, &b) == 0);
            CHECK_MSG(a.n == b.n && a.n > 100, "lobes %zu vs ref %zu", a.n, b.n);
            CHECK_NEAR(a.evis, b.evis, 1e-7, 0);
            CHECK_NEAR(a.vtot, b.vtot, 1e-9, 0);
            for (size_t j = 0; j < a.n && j < b.n; j++) {
                CHECK(fabs(gn_ip_dot(a.l[j].c, b.l[j].c) - 1) < 1e-12);
                CHECK_NEAR(a.l[j].a, b.l[j].a, 1e-7, 0);
                CHECK_NEAR(a.l[j].cmin, b.l[j].cmin, 1e-12, 0);
            }
            gn_ip_qset_free(&a);
            gn_ip_qset_free(&b);
        }
    }

    /* slice_eval against gn_interp_eval, and reflection reciprocal bit for bit */
    gn_bsdf_src src;
    gn_interp_src(ip, 0, &src);
    int nrec = 0;
    for (int k = 0; k < 6; k++) {
        double i[3];
        rnd_dir(&s, 45, 0, i);
        void *sl = src.slice_new(src.ctx, i);
        CHECK(sl != NULL);
        if (!sl)
            continue;
        for (int j = 0; j < 300; j++) {
            double ov[3];
            rnd_dir(&s, 88, j & 1, ov);
            double f = gn_interp_eval(ip, i, ov), g = src.slice_eval(sl, ov);
            CHECK_MSG(fabs(f - g) <= 1e-6 * fabs(f) + 1e-7 * peak, "slice %.17g vs eval %.17g", g,
                      f);
            if (!(j & 1)) {
                CHECK(gn_interp_eval(ip, ov, i) == f);
                nrec++;
            }
        }
        src.slice_free(sl);
    }
    CHECK(nrec == 6 * 150);
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_interp_fastq");
}
