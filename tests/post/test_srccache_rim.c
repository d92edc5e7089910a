/* test_srccache_rim.c — the slice cache's transmission reads near the horizon
 * (post/srccache.c): its projected tables hold f·|cos θo| at cell centres, and between the
 * outer ring of centres and the rim (θo ≳ 85° at 256², ≳ 80° at 64²) a read is clamped to
 * the ring. Against a source whose values are known exactly: light diffusely transmitted
 * and reflected, f = τ/π on the far side and ρ/π on the near side whatever the
 * directions (a Lambertian sheet), read through slices as the tree builder reads.
 *  - a read in the rim strip (θo 86°, 88°, 89.5°) returns τ/π to 1e-6 relative at both
 *    64² and 256²: the ring's f·|cos θo| divided by the ring's |cos θo|, where dividing
 *    by the read direction's own cosine grows without bound toward the rim;
 *  - T(θi) by gn_src_albedo (512² midpoint rule on the Shirley–Chiu square) at θi 0, 45,
 *    75 and 85° equals τ within 0.5 % at 64² and 0.1 % at 256², and R(θi) ρ within 0.1 %;
 *  - a read inside the ring (θo 30°, 70°) returns τ/π within 1.5 % (64²) and 0.1 %
 *    (256²): a bilinear read of the concave f·|cos θo| divided by |cos θo| at the read
 *    direction, exact at the centres only, a second-order error in the cell size. */
#include "check.h"
#include "post.h"

#include <math.h>

#define TAU 0.6
#define RHO 0.3

static double lam_eval(void *ctx, const double i[3], const double o[3])
{
    (void)ctx;
    return ((i[2] > 0) == (o[2] > 0) ? RHO : TAU) / M_PI;
}

static int slice_token;

static void *lam_slice_new(void *ctx, const double i[3])
{
    (void)ctx;
    (void)i;
    return &slice_token; /* a slice remembers nothing: f does not depend on i */
}

/* the slice's incidence is from the front (the cache tabulates front incidences only) */
static double lam_slice_eval(void *s, const double o[3])
{
    (void)s;
    return (o[2] > 0 ? RHO : TAU) / M_PI;
}

static void lam_slice_free(void *s)
{
    (void)s;
}

int main(void)
{
    gn_bsdf_src lam = {NULL, lam_eval, lam_slice_new, lam_slice_eval, lam_slice_free, 1};
    const int res[] = {64, 256};
    /* θo of the outer ring of centres, (1 − 1/res) in the disk: 79.9° and 84.9° */
    const double rim[] = {79.9, 84.93};
    /* bounds inside the ring (measured: −0.86 % and −0.037 % at θo 70°) and on T
     * (−0.25 % and −0.07 %): the bilinear read of a concave f·|cos θo| */
    const double inner[] = {0.015, 1e-3}, talb[] = {5e-3, 1e-3};
    for (int r = 0; r < 2; r++) {
        gn_src_cache *c = NULL;
        gn_err e;
        gn_err_clear(&e);
        CHECK(gn_src_cache_new(&lam, 1.0, res[r], 1u, 2, &c, &e) == 0);
        if (!c)
            continue;
        gn_bsdf_src s;
        gn_src_cache_src(c, &s);
        const double ti[] = {0, 45, 75, 85};
        for (int k = 0; k < 4; k++) {
            double t = ti[k] * M_PI / 180, i[3] = {sin(t), 0, cos(t)};
            const double to[] = {30, 70, 86, 88, 89.5};
            for (int j = 0; j < 5; j++) {
                double u = to[j] * M_PI / 180, ph = 0.7 + j;
                double o[3] = {sin(u) * cos(ph), sin(u) * sin(ph), -cos(u)};
                double f = s.eval(s.ctx, i, o);
                void *sl = s.slice_new(s.ctx, i);
                CHECK(sl != NULL);
                double g = sl ? s.slice_eval(sl, o) : -1;
                if (sl)
                    s.slice_free(sl);
                /* the strip: exact but for the float table; inside: second order */
                double tol = to[j] > rim[r] ? 1e-6 : inner[r];
                CHECK_NEAR(f, TAU / M_PI, tol, 0);
                CHECK_NEAR(g, TAU / M_PI, tol, 0);
            }
            double R, T;
            gn_src_albedo(&s, i, 512, &R, &T);
            CHECK_NEAR(T, TAU, talb[r], 0);
            CHECK_NEAR(R, RHO, 1e-3, 0);
        }
        gn_src_cache_free(c);
    }
    return check_done("test_srccache_rim");
}
