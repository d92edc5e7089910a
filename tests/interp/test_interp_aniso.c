/* test_interp_aniso.c — the interpolant of the aniso set (19 incidences, reflection only,
 * anisotropic GGX α 0.05 × 0.2 from gen_mountain): detected anisotropic, the Delaunay mesh
 * of the 19 directions with the counts derived by hand (pole, ring of 6 at 20°, staggered
 * ring at 40°, ring at 60°: h 6 → T = 2·19 − 2 − 6 = 30, E = 3·19 − 3 − 6 = 48), held-out
 * rel RMS on truth.txt, the reference model (tests/bsdf/bsdf_ref.h) at incidences inside
 * the mesh that were not measured, and albedo at the measured ones against
 * gn_walter_albedo. */
#include "check.h"
#include "interp_tu.h"

int main(void)
{
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(fd_load_set(&d, "aniso", &e) == 0, "%s", e.msg);
    CHECK(gn_fit_data_weights(&d, 8, &e) == 0);
    gn_walter_params p;
    CHECK(fd_truth("aniso", &p) == 0);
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
        return check_done("test_interp_aniso");
    fprintf(stderr, "build %.2f s (lobes %.2f plans %.2f), %zu lobes\n", st.seconds,
            st.seconds_lobes, st.seconds_plans, st.nlobes);
    CHECK(st.symmetry == GN_SYM_ANISO && st.nincident == 19 && !st.synthesized_normal);
    CHECK_MSG(st.nvertices == 19 && st.nedges == 48 && st.ntriangles == 30, "V %zu E %zu T %zu",
              st.nvertices, st.nedges, st.ntriangles);
    CHECK(gn_interp_parts(ip) == (1u << GN_PART_RF));

    tu_err r = {0}, t = {0};
    CHECK(tu_truth(ip, "aniso", &r, &t) == 19 * 300);
    fprintf(stderr, "truth: R rel %.4f log %.4f\n", tu_rel(&r), tu_log(&r));
    CHECK(tu_rel(&r) <= 0.30); /* dominated by θo 83–85° at θi 60°, beyond the scans */
    CHECK(t.n == 0);
    /* no transmission was measured: 0 */
    {
        double i[3], ov[3];
        gn_dir_from_pab(30, 0, i);
        gn_dir_from_pab(150, 180, ov);
        CHECK(gn_interp_eval(ip, i, ov) == 0);
    }

    /* unmeasured incidences inside the mesh (edges and triangles, θi ≤ 55°) */
    tu_err ur = {0}, ut = {0};
    uint64_t s = 7;
    const double q[][2] = {{10, 0}, {20, 30}, {30, 15}, {30, 45}, {10, 100}, {47, 20}, {33, 200}};
    for (int k = 0; k < 7; k++)
        tu_model(ip, &p, q[k][0], q[k][1], 600, 1, &s, &ur, &ut);
    fprintf(stderr, "unmeasured: R rel %.4f log %.4f\n", tu_rel(&ur), tu_log(&ur));
    CHECK(tu_rel(&ur) <= 0.15);

    for (int k = 0; k < 4; k++) {
        const double th[] = {0, 20, 40, 60}, ph[] = {0, 60, 90, 300};
        double i[3], R, T, Rm, Tm;
        gn_dir_from_pab(th[k], ph[k], i);
        gn_interp_albedo(ip, i, &R, &T);
        CHECK(gn_walter_albedo(&m, i, 64, &Rm, &Tm) == 0);
        fprintf(stderr, "albedo θi %4.1f φi %5.1f: R %.4f / %.4f\n", th[k], ph[k], R, Rm);
        CHECK_NEAR(R, Rm, 0.03, 0);
        CHECK(T == 0);
    }
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_interp_aniso");
}
