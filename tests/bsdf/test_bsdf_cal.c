/* test_bsdf_cal.c — the GN_MODEL_WALTER_CAL variant against RADIANCE's
 * src/cal/cal/WalterBSDF.cal written out literally below (the file's names, its
 * expression forms, its default parameters and three more sets), and where it parts from
 * the physical form: reflection identical; light from the front with η > 1: equal wherever
 * the physical lobe is non-zero, and > 0 on back-facing microfacets where the physical
 * lobe is 0 (χ⁺); light from the back: σ_i stays on i's side, so the two differ;
 * σ_i > σ_o: the cal transmission is identically 0; extra transmitted energy. */
#include "bsdf.h"
#include "bsdf_tu.h"
#include "check.h"

#include <stdint.h>

/* ---- WalterBSDF.cal, literally ---- */
typedef struct {
    double kdinr, ksinr, f0r, alpha_r, ksint, sigma_i, sigma_o, f0t, alpha_t;
} calp;

static double s(double x) { return x * x; }
static double cabs_(double x) { return x > 0 ? x : -x; } /* abs(x) : if(x, x, -x) */
static double noneg(double x) { return x > 0 ? x : 0; }  /* noneg(x) : if(x, x, 0) */

static double Gr(const calp *p, double x) { return 2 / (1 + sqrt(1 + s(p->alpha_r) * (1 - s(x)) / s(x))); }
static double Fr(const calp *p, double w) { return p->f0r + (1 - p->f0r) * pow(1 - w, 5); }
static double Dr(const calp *p, double htn) { return s(p->alpha_r) / M_PI / s(s(htn) * (s(p->alpha_r) - 1) + 1); }
static double lobe3r(const calp *p, double wihr, double win, double won, double htn)
{
    return Fr(p, wihr) * Dr(p, htn) * Gr(p, win) * Gr(p, won) / (4 * win * won);
}
static double lobe2r(const calp *p, double ix, double iy, double iz, double ox, double oy,
                     double oz, double htx, double hty, double htz, double nf)
{
    (void)ox, (void)oy;
    return lobe3r(p, (ix * htx + iy * hty + iz * htz) * nf, iz, oz, htz * nf);
}
static double lobe1r(const calp *p, double ix, double iy, double iz, double ox, double oy,
                     double oz, double htx, double hty, double htz)
{
    return lobe2r(p, ix, iy, iz, ox, oy, oz, htx, hty, htz, 1 / sqrt(s(htx) + s(hty) + s(htz)));
}
static double Gt(const calp *p, double x) { return 2 / (1 + sqrt(1 + s(p->alpha_t) * (1 - s(x)) / s(x))); }
static double Ft(const calp *p, double w) { return p->f0t + (1 - p->f0t) * pow(1 - w, 5); }
static double Dt(const calp *p, double htn) { return s(p->alpha_t) / M_PI / s(s(htn) * (s(p->alpha_t) - 1) + 1); }
static double lobe3t(const calp *p, double wiht, double woht, double win, double won, double htn)
{
    return cabs_(wiht * woht / (win * won)) * s(p->sigma_o) * (1 - Ft(p, wiht)) * Dt(p, htn) *
           Gt(p, win) * Gt(p, won) / s(p->sigma_i * wiht + p->sigma_o * woht);
}
static double lobe2t(const calp *p, double ix, double iy, double iz, double ox, double oy,
                     double oz, double htx, double hty, double htz, double nf)
{
    return lobe3t(p, (ix * htx + iy * hty + iz * htz) * nf, (ox * htx + oy * hty + oz * htz) * nf,
                  iz, oz, htz * nf);
}
static double lobe1t(const calp *p, double ix, double iy, double iz, double ox, double oy,
                     double oz, double htx, double hty, double htz)
{
    return lobe2t(p, ix, iy, iz, ox, oy, oz, htx, hty, htz, 1 / sqrt(s(htx) + s(hty) + s(htz)));
}
/* walter(ix,iy,iz,ox,oy,oz) : if(iz*oz, kdinr/PI + ksinr*lobe1r(..., i+o),
 *                                        ksint*noneg(lobe1t(..., -sigma_i*i-sigma_o*o))) */
static double walter(const calp *p, double ix, double iy, double iz, double ox, double oy, double oz)
{
    if (iz * oz > 0)
        return p->kdinr / M_PI + p->ksinr * lobe1r(p, ix, iy, iz, ox, oy, oz, ix + ox, iy + oy, iz + oz);
    return p->ksint * noneg(lobe1t(p, ix, iy, iz, ox, oy, oz, -p->sigma_i * ix - p->sigma_o * ox,
                                   -p->sigma_i * iy - p->sigma_o * oy,
                                   -p->sigma_i * iz - p->sigma_o * oz));
}

/* ---- helpers ---- */
static uint64_t rs = 0xD1B54A32D192ED03ull;
static double urand(void)
{
    return tu_xorshift(&rs);
}
static void rdir(double v[3])
{
    tu_rdir(&rs, v);
}

static gn_walter_params from_cal(const calp *c, gn_model m)
{
    gn_walter_params p = { .model = m, .kd = c->kdinr, .ksr = c->ksinr, .f0r = c->f0r,
                           .alpha_r = c->alpha_r, .kst = c->ksint, .f0t = c->f0t,
                           .alpha_t = c->alpha_t, .eta_i = c->sigma_i, .eta_o = c->sigma_o };
    return p;
}

/* T(θi) of the cal lobe by brute force over o (the quadrature does not cover it). */
static double cal_T(const gn_walter *m, const double i[3])
{
    enum { NM = 600, NP = 1200 };
    double sum = 0;
    for (int a = 0; a < NM; a++) {
        double mu = (a + 0.5) / NM, st = sqrt(1 - mu * mu);
        for (int b = 0; b < NP; b++) {
            double ph = 2 * M_PI * (b + 0.5) / NP, o[3] = { st * cos(ph), st * sin(ph), -mu };
            sum += gn_walter_value(m, i, o) * mu;
        }
    }
    return sum * (1.0 / NM) * (2 * M_PI / NP);
}

int main(void)
{
    /* the file's own parameters, then wider/narrower lobes and a denser "back" */
    calp sets[] = {
        { 0.0, 1.0, 0.277605834967475, 0.077419771872748, 0.126221381019119, 1.434228082595141,
          1.656368055960319, 0.2, 0.149990535073450 },
        { 0.05, 0.9, 0.04, 0.01, 0.8, 1.0, 1.5, 0.04, 0.02 },
        { 0.05, 0.9, 0.04, 0.3, 0.8, 1.0, 1.5, 0.04, 0.5 },
        { 0.02, 0.5, 0.5, 1.0, 0.6, 1.2, 3.0, 0.3, 1.0 },
    };
    double worst = 0;
    long n_front = 0, n_backfacing = 0, n_below = 0, n_front_of = 0, n_equal = 0, n_backside_diff = 0, n_backside = 0;
    for (size_t k = 0; k < sizeof sets / sizeof sets[0]; k++) {
        const calp *c = &sets[k];
        gn_walter_params pc = from_cal(c, GN_MODEL_WALTER_CAL), pp = from_cal(c, GN_MODEL_WALTER);
        gn_walter mc, mp;
        CHECK(gn_walter_init(&mc, &pc, NULL) == 0);
        CHECK(gn_walter_init(&mp, &pp, NULL) == 0);
        double eta = c->sigma_o / c->sigma_i;
        for (int r = 0; r < 40000; r++) {
            double i[3], o[3];
            rdir(i);
            rdir(o);
            if (r % 4 == 0) { /* near the mirror / straight-through directions */
                o[0] = -i[0] + 0.3 * c->alpha_t * (urand() - 0.5);
                o[1] = -i[1] + 0.3 * c->alpha_t * (urand() - 0.5);
                o[2] = (r % 8 ? 1 : -1) * i[2];
                double n = sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
                o[0] /= n, o[1] /= n, o[2] /= n;
            }
            if (i[2] * o[2] == 0)
                continue;
            double lit = walter(c, i[0], i[1], i[2], o[0], o[1], o[2]);
            double lib = gn_walter_value(&mc, i, o);
            double e = fabs(lib - lit) / fmax(fabs(lit), 1e-300);
            if (lit == 0)
                e = fabs(lib) > 1e-14 ? 1 : 0;
            worst = fmax(worst, e);
            CHECK_MSG(e < 1e-10, "set %zu i (%.17g %.17g %.17g) o (%.17g %.17g %.17g): lib %.17g "
                      "literal %.17g", k, i[0], i[1], i[2], o[0], o[1], o[2], lib, lit);
            double phys = gn_walter_value(&mp, i, o);
            if (i[2] * o[2] > 0) {
                CHECK_MSG(fabs(phys - lib) <= 1e-14 * lib, "reflection: cal %.17g phys %.17g", lib, phys);
                continue;
            }
            if (i[2] > 0) {
                n_front++;
                if (phys > 0) {
                    n_equal++;
                    CHECK_MSG(fabs(phys - lib) <= 1e-13 * phys, "front: cal %.17g phys %.17g", lib, phys);
                } else if (lib > 0) {
                    /* χ⁺ fails for the physical form: the microfacet normal
                     * ĥ = −(i + ηo)/|…| points below the surface (the cal's D is even in ĥ),
                     * or o lies in front of the microfacet (o·ĥ ≥ 0) */
                    double h[3] = { -(i[0] + eta * o[0]), -(i[1] + eta * o[1]), -(i[2] + eta * o[2]) };
                    double oh = o[0] * h[0] + o[1] * h[1] + o[2] * h[2];
                    CHECK_MSG(h[2] < 0 || oh >= 0, "cal > 0, physical 0: h_z %g, o·h %g", h[2], oh);
                    if (h[2] < 0)
                        n_below++;
                    else
                        n_front_of++;
                    n_backfacing++;
                }
            } else if (lib > 0 || phys > 0) {
                n_backside++;
                if (fabs(lib - phys) > 1e-6 * fmax(lib, phys))
                    n_backside_diff++;
            }
        }
    }
    printf("cal vs literal WalterBSDF.cal: max rel err %.2e; light from the front: %ld pairs, "
           "equal where physical > 0: %ld, cal > 0 with physical 0: %ld (%.1f %%; microfacet normal "
           "below the surface %ld, o in front of the microfacet %ld); light from the back: %ld "
           "pairs, differ: %ld\n",
           worst, n_front, n_equal, n_backfacing, 100.0 * n_backfacing / n_front, n_below,
           n_front_of, n_backside, n_backside_diff);
    CHECK(n_backfacing > 100);
    CHECK(n_backside_diff > n_backside / 2);

    /* σ_i > σ_o: the cal transmission vanishes (i·ĥ < 0 always → noneg) */
    calp dense = { 0, 1, 0.04, 0.2, 1, 1.5, 1.0, 0.04, 0.3 };
    int nonzero = 0;
    for (int r = 0; r < 20000; r++) {
        double i[3], o[3];
        rdir(i);
        rdir(o);
        if (i[2] * o[2] < 0 && walter(&dense, i[0], i[1], i[2], o[0], o[1], o[2]) != 0)
            nonzero++;
    }
    CHECK(nonzero == 0);
    gn_walter_params pd = from_cal(&dense, GN_MODEL_WALTER_CAL);
    gn_walter md;
    CHECK(gn_walter_init(&md, &pd, NULL) == 0);
    double i0[3] = { 0, 0, 1 }, o0[3] = { 0, 0, -1 };
    CHECK(gn_walter_value(&md, i0, o0) == 0);

    /* extra transmitted energy at θi = 60° (η = 1.5): cal counts back-facing microfacets */
    static const double at[] = { 0.05, 0.3, 0.8 };
    for (int k = 0; k < 3; k++) {
        calp c = { 0, 0, 0.04, 0.1, 1, 1.0, 1.5, 0.04, at[k] };
        gn_walter_params pc = from_cal(&c, GN_MODEL_WALTER_CAL), pp = from_cal(&c, GN_MODEL_WALTER);
        gn_walter mc, mp;
        CHECK(gn_walter_init(&mc, &pc, NULL) == 0);
        CHECK(gn_walter_init(&mp, &pp, NULL) == 0);
        double i[3], R, T;
        gn_dir_from_pab(60, 0, i);
        CHECK(gn_walter_albedo(&mp, i, 64, &R, &T) == 0);
        double Tc = cal_T(&mc, i), Tp = cal_T(&mp, i);
        printf("theta_i 60, alpha_t %.2f: T physical %.5f (brute %.5f), T cal %.5f (%+.2f %%)\n",
               at[k], T, Tp, Tc, 100 * (Tc / T - 1));
        CHECK(Tc >= T);
        CHECK_NEAR(Tp, T, 2e-3, 0);
    }
    return check_done("test_bsdf_cal");
}
