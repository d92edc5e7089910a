/* test_iacc_tlog.c — transmission tails of the walter-iso interpolant (gen_mountain's set:
 * 6 incidences, 1 % + 1e-4 sr⁻¹ noise) against independent references: log RMS on
 * truth.txt (the long-double textbook model of tests/bsdf/bsdf_ref.h) and on the reference
 * model at unmeasured incidences; at truth points where that model is exactly 0 (beyond the
 * cone where the refracting microfacet would face away) the interpolant must be ≈ 0 too;
 * the T albedo against gn_walter_albedo's quadrature; reflection no worse than before;
 * the support survives save → load and reaches the slice tables. On main before the
 * support masks: T truth log RMS 0.81, 0.7 of the zero points above 1e-3. */
#include "check.h"
#include "../interp/interp_tu.h"

#include <unistd.h>

/* Truth points with an exactly-zero reference: how many, and how many the interpolant
 * puts above 1e-3 sr⁻¹ (the log error's floor). */
static void zero_points(const gn_interp *ip, size_t *nz, size_t *nbad)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/mountain/walter-iso/truth.txt", check_data_dir());
    FILE *f = fopen(path, "r");
    *nz = *nbad = 0;
    if (!f)
        return;
    char line[512];
    while (fgets(line, sizeof line, f)) {
        double ti, pi, to, po, y;
        if (line[0] == '#' || sscanf(line, "%lf %lf %lf %lf %lf", &ti, &pi, &to, &po, &y) != 5)
            continue;
        double i[3], o[3];
        gn_dir_from_pab(ti, pi, i);
        gn_dir_from_pab(to, po, o);
        if (i[2] * o[2] > 0 || y != 0)
            continue;
        (*nz)++;
        *nbad += gn_interp_eval(ip, i, o) > 1e-3;
    }
    fclose(f);
}

int main(void)
{
    gn_fit_data d;
    gn_walter_params p;
    gn_walter m;
    gn_interp *ip = tu_build_set("walter-iso", &d, &p, &m);
    if (!ip)
        return check_done("test_iacc_tlog");
    gn_err e;
    gn_err_clear(&e);

    tu_err r = {0}, t = {0};
    CHECK(tu_truth(ip, "walter-iso", &r, &t) == 6000);
    fprintf(stderr, "truth: R rel %.4f log %.4f | T rel %.4f log %.4f\n", tu_rel(&r), tu_log(&r),
            tu_rel(&t), tu_log(&t));
    CHECK(tu_log(&t) <= 0.40); /* main: 0.81 */
    CHECK(tu_rel(&t) <= 0.05);
    CHECK(tu_log(&r) <= 0.10); /* reflection as before (0.083) */
    CHECK(tu_rel(&r) <= 0.08);

    size_t nz, nbad;
    zero_points(ip, &nz, &nbad);
    fprintf(stderr, "truth points with f = 0: %zu, interpolant above 1e-3: %zu\n", nz, nbad);
    CHECK(nz > 1000); /* by hand: ~70 % of gen_mountain's T truth points lie outside */
    CHECK(nbad * 20 <= nz);

    /* unmeasured incidences against the reference model */
    tu_err ur = {0}, ut = {0};
    uint64_t s = 7;
    const double th[] = {7.5, 22.5, 37.5, 52.5, 67.5};
    for (int k = 0; k < 5; k++)
        tu_model(ip, &p, th[k], 0, 600, 2, &s, &ur, &ut);
    fprintf(stderr, "unmeasured: R rel %.4f log %.4f | T rel %.4f log %.4f\n", tu_rel(&ur),
            tu_log(&ur), tu_rel(&ut), tu_log(&ut));
    CHECK(tu_log(&ut) <= 0.50);
    CHECK(tu_rel(&ut) <= 0.10);

    /* T albedo against the model's quadrature, measured and unmeasured incidences */
    for (double ti = 0; ti <= 75; ti += 7.5) {
        double i[3], R, T, Rm, Tm;
        gn_dir_from_pab(ti, 0, i);
        gn_interp_albedo(ip, i, &R, &T);
        CHECK(gn_walter_albedo(&m, i, 64, &Rm, &Tm) == 0);
        fprintf(stderr, "albedo θi %4.1f: T %.4f / %.4f (%+.2f %%)\n", ti, T, Tm,
                100 * (T / Tm - 1));
        CHECK_NEAR(T, Tm, 0.02, 0);
    }

    /* save → load keeps the supports: identical values where the mask cuts */
    char path[4200];
    snprintf(path, sizeof path, "%s/test_iacc_tlog.interp", check_data_dir());
    CHECK_MSG(gn_interp_save(ip, path, &e) == 0, "%s", e.msg);
    gn_interp *ip2 = NULL;
    CHECK_MSG(gn_interp_load(path, &ip2, &e) == 0, "%s", e.msg);
    unlink(path);
    if (ip2) {
        tu_err r2 = {0}, t2 = {0};
        tu_truth(ip2, "walter-iso", &r2, &t2);
        CHECK_NEAR(tu_log(&t2), tu_log(&t), 0, 1e-12);
        gn_interp_free(ip2);
    }

    /* the slice table's transmission cells carry the mask: at normal incidence the model
     * is 0 beyond 48.2° from −z (cos θh = (1.5 cos θ − 1)/|…| < 0 for cos θ < 1/1.5) */
    enum { RES = 64 };
    gn_bsdf_src src;
    gn_interp_src(ip, 0, &src);
    float *tab = malloc(2 * RES * RES * sizeof *tab);
    double i0[3] = {0, 0, 1};
    CHECK(tab && gn_interp_src_table(&src, i0, RES, tab) == 0);
    size_t nout = 0, nhigh = 0;
    for (int a = 0; tab && a < RES; a++)
        for (int b = 0; b < RES; b++) {
            double dd[2];
            gn_sc_square_to_disk((a + 0.5) / RES, (b + 0.5) / RES, dd);
            double z = sqrt(fmax(0, 1 - dd[0] * dd[0] - dd[1] * dd[1]));
            if (z >= 1 / 1.5 - 0.03) /* within ≈ 2° of the edge or inside */
                continue;
            nout++;
            nhigh += tab[RES * RES + a * RES + b] > 1e-3;
        }
    fprintf(stderr, "table cells beyond the edge: %zu, above 1e-3: %zu\n", nout, nhigh);
    CHECK(nout > 1000 && nhigh * 20 <= nout);
    free(tab);
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_iacc_tlog");
}
