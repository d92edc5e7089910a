/* test_tree_normal.c — a TT3 reflection tree under RADIANCE's -g 6 size (440 kB) keeps
 * its energy at exactly normal incidence in both argument orders: the exact walter-iso
 * model (narrow lobe, α 0.08) built by gn_ttree_build, read through gn_ttree_pos and
 * gn_ttree_lookup (tth_query: the reader's own mapping), its directional albedo
 * Σ tree · π/N² over an N² Shirley–Chiu out grid with i = (0, 0, 1) exactly — forward
 * f(n, o) and reversed f(o, n) (where the reader lands on the corner (0.5, 0.5) of the out
 * square for every o) — and at θi 0.5°, 5°, 30°, 60° forward, against the long-double
 * textbook model bsdf_ref.h integrated on an independent polar grid (u = sin²θo uniform ×
 * φ), within 2 %. Before tt_centre_even the reversed normal albedo read +9 % high (the
 * reader always took the quadrant holding the mirror peak); the XML written from it
 * showed R(0°) 0.0611 against 0.0559. */
#include "tt_common.h"
#include "tt_heldout.h"

/* ∫ f cos dω at incidence θ (radians), long-double model, midpoint in u = sin²θo and φ. */
static double ref_albedo(double th)
{
    double i[3] = { sin(th), 0, cos(th) };
    const int nu = 1200, np = 480;
    long double s = 0;
    for (int a = 0; a < nu; a++) {
        double u = (a + 0.5) / nu, st = sqrt(u), ct = sqrt(1 - u);
        for (int b = 0; b < np; b++) {
            double p = (b + 0.5) * 2 * M_PI / np;
            double o[3] = { st * cos(p), st * sin(p), ct };
            s += ref_f(&TT_ISO, i, o);
        }
    }
    return (double)(s * PI_L / ((long double)nu * np)); /* ½ du dφ: ½ · 2π · mean */
}

/* Σ over an n² out grid of the tree at (i, o), or at (o, i) when rev, × π/n². */
static double tree_albedo(const gn_ttree *t, const double i[3], int rev, int n)
{
    double s = 0;
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            double d[2];
            gn_sc_square_to_disk((a + 0.5) / n, (b + 0.5) / n, d);
            double o[3] = { d[0], d[1], sqrt(fmax(0, 1 - d[0] * d[0] - d[1] * d[1])) };
            s += rev ? tth_query(t, GN_PART_RF, o, i) : tth_query(t, GN_PART_RF, i, o);
        }
    return s * M_PI / ((double)n * n);
}

int main(void)
{
    gn_walter w;
    gn_bsdf_src src;
    gn_ttree_opts o;
    tt_setup(&TT_ISO, 3, &w, &src, &o);
    o.max_bytes = 440000;
    gn_ttree t;
    gn_ttree_init(&t, 3);
    gn_ttree_stats st;
    gn_err e = { 0 };
    int rc = gn_ttree_build(&t, GN_PART_RF, &src, &o, &st, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return check_done("test_tree_normal");
    CHECK_MSG(gn_ttree_text_bytes(&t) <= 440000, "%zu bytes", gn_ttree_text_bytes(&t));

    const double n0[3] = { 0, 0, 1 };
    double r0 = ref_albedo(0), fw = tree_albedo(&t, n0, 0, 512), rv = tree_albedo(&t, n0, 1, 512);
    fprintf(stderr, "TT3 rf %zu B: R(0°) ref %.5f, tree forward %.5f (%+.4f), reversed %.5f (%+.4f)\n",
            gn_ttree_text_bytes(&t), r0, fw, fw / r0 - 1, rv, rv / r0 - 1);
    CHECK_MSG(fabs(fw / r0 - 1) <= 0.02, "forward R(0°) %.5f against %.5f", fw, r0);
    CHECK_MSG(fabs(rv / r0 - 1) <= 0.02, "reversed R(0°) %.5f against %.5f", rv, r0);
    static const double ths[] = { 0.5, 5, 30, 60 };
    for (int k = 0; k < 4; k++) {
        double th = ths[k] * M_PI / 180, i[3] = { sin(th), 0, cos(th) };
        double r = ref_albedo(th), a = tree_albedo(&t, i, 0, 512);
        fprintf(stderr, "  R(%g°) ref %.5f tree %.5f (%+.4f)\n", ths[k], r, a, a / r - 1);
        CHECK_MSG(fabs(a / r - 1) <= 0.02, "R(%g°) %.5f against %.5f", ths[k], a, r);
    }
    gn_ttree_free(&t);
    return check_done("test_tree_normal");
}
