/* test_fit_stiff.c — the stiff and extreme cases of issue §4 on synthetic data (notes §8
 * protocol: Fibonacci directions + zoom scans of the peaks, 2 % multiplicative + additive
 * noise, so negatives appear as after dark subtraction): near-specular lobes (α 1e-3 /
 * 2e-3, peak ~1e6 × the diffuse floor), grazing-heavy incidence (to 85°, outputs to 89°),
 * a sparse incident set (θi 0 and 45: no grazing data, f0r must be flagged and fixed),
 * η close to 1 (the αt–η banana valley), and 1 % NaN + corrupted negatives. Each must
 * recover αr, αt, η (tolerances per case below) and the stated flags. */
#include "fitdata.h"

typedef struct truth {
    double kd, ksr, f0r, ar, t, at, eta;
} truth;

static void make_model(const truth *t, gn_walter *m)
{
    gn_walter_params p = {0};
    p.model = GN_MODEL_WALTER;
    p.kd = t->kd, p.ksr = t->ksr, p.f0r = t->f0r, p.alpha_r = t->ar;
    p.alpha_rx = p.alpha_ry = t->ar;
    p.alpha_t = t->at, p.eta_i = 1.0, p.eta_o = t->eta;
    p.f0t = 0.0, p.kst = t->t;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_walter_init(m, &p, &e) == 0, "%s", e.msg);
}

/* Synthesize, fit, compare; returns the result's flags. */
static unsigned run(const char *tag, const truth *t, const double *ti, int nti, int n_dir,
                    int n_zoom, double zoom, double tomax, double frac_bad, double tol,
                    gn_fit_opts *o, double *out_f0r)
{
    gn_walter m;
    make_model(t, &m);
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_err e;
    gn_err_clear(&e);
    gn_fit_synth_spec sp = {ti, NULL, nti, n_dir, n_zoom, zoom, 6.0, tomax, 0.02, 2e-4,
                            frac_bad, 7};
    CHECK_MSG(gn_fit_synth(&d, &m, &sp, &e) == 0, "%s", e.msg);
    CHECK(gn_fit_data_weights(&d, 8, &e) == 0);
    gn_fit_data_hold_out(&d, 0.1, 3);
    double ymax = 0;
    for (size_t j = 0; j < d.n; j++)
        ymax = fmax(ymax, d.s[j].y);
    fprintf(stderr, "%s: %zu samples, %zu negatives, %zu non-finite dropped, peak/floor %.3g\n",
            tag, d.n, d.negatives, d.dropped_nonfinite, ymax / (t->kd / M_PI));
    if (t->ar <= 1e-3)
        CHECK(ymax / (t->kd / M_PI) > 1e6);
    gn_fit_result r;
    int rc = gn_fit_walter(&d, o, &r, &e);
    CHECK_MSG(rc == 0, "%s: %s", tag, e.msg);
    if (rc)
        return ~0u;
    fd_print(tag, &r);
    CHECK_MSG(fd_rel(r.params.alpha_r, t->ar) < tol, "%s alpha_r %g vs %g", tag,
              r.params.alpha_r, t->ar);
    CHECK_MSG(fd_rel(r.params.alpha_t, t->at) < tol, "%s alpha_t %g vs %g", tag,
              r.params.alpha_t, t->at);
    CHECK_MSG(fd_rel(r.params.eta_o - 1.0, t->eta - 1.0) < tol, "%s eta %g vs %g", tag,
              r.params.eta_o, t->eta);
    CHECK_MSG(fd_rel(r.params.ksr, t->ksr) < 4 * tol, "%s ksr %g vs %g", tag, r.params.ksr,
              t->ksr);
    CHECK_MSG(fd_rel(r.p[GN_FP_T], t->t) < 4 * tol, "%s t %g vs %g", tag, r.p[GN_FP_T], t->t);
    CHECK_MSG(!(r.flags & GN_FLAG_AT_BOUND), "%s: at bound", tag);
    if (out_f0r)
        *out_f0r = r.params.f0r;
    unsigned fl = r.flags;
    gn_fit_result_free(&r);
    gn_fit_data_free(&d);
    return fl;
}

int main(void)
{
    const double six[] = {0, 15, 30, 45, 60, 75};
    gn_fit_opts o;
    gn_fit_opts_default(&o);

    /* near-specular: α 1e-3 / 2e-3; peak over floor ~1e6 */
    truth ns = {0.03, 1.0, 0.04, 1e-3, 0.864, 2e-3, 1.25};
    unsigned fl = run("near-specular", &ns, six, 6, 2000, 600, 0.6, 85, 0, 0.03, &o, NULL);
    /* α_t 2e-3 at η 1.25: half-width 0.015°, below the default 1 mrad resolution */
    CHECK(fl & GN_FLAG_BELOW_RESOLUTION);

    /* grazing-heavy: incidence to 85°, outputs to 89° */
    truth base = {0.03, 1.0, 0.04, 0.04, 0.864, 0.12, 1.25};
    const double graz[] = {60, 70, 80, 85};
    double f0r = 0;
    fl = run("grazing", &base, graz, 4, 2000, 400, 4.0, 89, 0, 0.02, &o, &f0r);
    CHECK(!(fl & GN_FLAG_F0R_UNDETERMINED));
    CHECK_MSG(fabs(f0r - 0.04) < 0.01, "grazing f0r %g", f0r);

    /* sparse: θi 0 and 45 only: f0r undetermined, fixed, flagged */
    const double two[] = {0, 45};
    fl = run("sparse", &base, two, 2, 800, 300, 4.0, 85, 0, 0.02, &o, &f0r);
    CHECK(fl & GN_FLAG_F0R_UNDETERMINED);
    CHECK(f0r == o.f0r_fixed);

    /* η close to 1: the transmitted lobe collapses to w ≈ αt(1 − 1/η) */
    truth eta1 = {0.03, 1.0, 0.04, 0.04, 0.864, 0.12, 1.02};
    run("eta-near-1", &eta1, six, 6, 2000, 600, 0.8, 85, 0, 0.03, &o, NULL);

    /* 1 % of the values NaN or corrupted negative: dropped/counted and kept; robust polish */
    gn_fit_opts orob = o;
    orob.robust_scale = 0.05;
    run("bad-values", &base, six, 6, 2000, 400, 4.0, 85, 0.01, 0.02, &orob, NULL);
    return check_done("test_fit_stiff");
}
