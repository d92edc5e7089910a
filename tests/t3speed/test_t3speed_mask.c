/* test_t3speed_mask.c — the support mask's certain zones (gn_ip_sup_zbounds, which
 * gn_interp_src_table uses to skip gn_ip_qset_mask's two atan2 and to splat only the rows
 * and columns a transmission support can reach), against independent references:
 *  - hand-made query sets (random centre, frame, radii) and directions, random and placed
 *    just inside and outside each zone's edge: where z = o·c is above zin the mask
 *    computed here in long double from its definition (atan2l of the frame coordinates,
 *    the radius linear between bin centres, the 1° ramp) is exactly 1, below zout exactly
 *    0, and gn_ip_qset_mask agrees; directions 1e-6 rad inside a zone's edge are in it (the
 *    margins are no wider than stated), and no zones without a support or with a NaN radius;
 *  - the walter-iso interpolant's tables (128 cells a side: the coarse path too) against
 *    its forward interpolation gn_ip_eval_fwd at the cell centres, both hemispheres, at
 *    θi 0°, 30°, 60°, 75°: the DSF within 2e-4 of its peak and 5e-3 relative where above
 *    1 % of it (as tests/interp/test_interp_recip bounds it at 32 cells), never 0 where
 *    the forward DSF exceeds 1e-6 of the peak (the splats' bounding box cuts nothing),
 *    with the transmission support zeroing some cells where the forward value is 0. */
#include "check.h"
#include "../interp/interp_tu.h"
#include "../../interp/internal.h"

#include <stdint.h>
#include <stdlib.h>

static uint64_t rng(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double unif(uint64_t *s)
{
    return (double)(rng(s) >> 11) * 0x1.0p-53;
}

static void rand_unit(uint64_t *s, double v[3])
{
    double z = 2 * unif(s) - 1, ph = 2 * M_PI * unif(s), r = sqrt(fmax(0, 1 - z * z));
    v[0] = r * cos(ph), v[1] = r * sin(ph), v[2] = z;
}

/* The mask's definition (interp/internal.h) in long double. */
static long double mask_ld(const ip_qset *q, const double o[3])
{
    long double x = 0, y = 0, z = 0;
    for (int k = 0; k < 3; k++) {
        x += (long double)o[k] * q->se1[k];
        y += (long double)o[k] * q->se2[k];
        z += (long double)o[k] * q->sc[k];
    }
    long double psi = atan2l(y, x), rho = atan2l(hypotl(x, y), z);
    const long double pi = 3.141592653589793238462643383279502884L;
    long double u = (psi + pi) / (2 * pi) * IP_NSUP - 0.5L, fl = floorl(u), t = u - fl;
    int a = (int)fl % IP_NSUP;
    a += a < 0 ? IP_NSUP : 0;
    int b = (a + 1) % IP_NSUP;
    long double r = (1 - t) * q->sr[a] + t * q->sr[b], ramp = pi / 180;
    if (rho <= r)
        return 1;
    if (rho >= r + ramp)
        return 0;
    return 1 - (rho - r) / ramp;
}

/* Unit direction at angle th from q's centre, azimuth ph in its frame. */
static void at_angle(const ip_qset *q, double th, double ph, double o[3])
{
    for (int k = 0; k < 3; k++)
        o[k] = cos(th) * q->sc[k] + sin(th) * (cos(ph) * q->se1[k] + sin(ph) * q->se2[k]);
    double n = sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    for (int k = 0; k < 3; k++)
        o[k] /= n;
}

static void zones(void)
{
    uint64_t s = 0x7357a5c0ffeeull;
    long n1 = 0, n0 = 0, nring = 0, bad = 0, bad_q = 0, miss = 0;
    for (int set = 0; set < 200; set++) {
        ip_qset q;
        memset(&q, 0, sizeof q);
        q.son = 1;
        rand_unit(&s, q.sc);
        gn_ip_sup_frame(q.sc, q.se1, q.se2);
        /* radii: a band anywhere in [0.3°, 100°], some supports nearly round */
        double lo = (0.3 + 80 * unif(&s)) * M_PI / 180, w = (set % 4 ? 20 : 0.5) * unif(&s);
        for (int k = 0; k < IP_NSUP; k++)
            q.sr[k] = (float)(lo + w * M_PI / 180 * unif(&s));
        double rmin = HUGE_VAL, rmax = 0;
        for (int k = 0; k < IP_NSUP; k++)
            rmin = fmin(rmin, q.sr[k]), rmax = fmax(rmax, q.sr[k]);
        double zin, zout;
        gn_ip_sup_zbounds(&q, &zin, &zout);
        for (int j = 0; j < 400; j++) {
            double o[3];
            if (j < 200) {
                rand_unit(&s, o);
            } else { /* about the zones' edges: ±1e-6, ±2e-7, ±5e-8 rad */
                static const double d[6] = {-1e-6, -2e-7, -5e-8, 5e-8, 2e-7, 1e-6};
                double edge = j & 1 ? rmax + M_PI / 180 : rmin;
                at_angle(&q, edge + d[j % 6], 2 * M_PI * unif(&s), o);
                /* 1e-6 inside a zone: must be in it */
                if (j % 6 == 0 && !(j & 1))
                    miss += !(gn_ip_dot(o, q.sc) > zin);
                if (j % 6 == 5 && (j & 1))
                    miss += !(gn_ip_dot(o, q.sc) < zout);
            }
            double z = gn_ip_dot(o, q.sc);
            long double m = mask_ld(&q, o);
            double mq = gn_ip_qset_mask(&q, o);
            if (z > zin) {
                n1++;
                bad += m != 1;
                bad_q += mq != 1;
            } else if (z < zout) {
                n0++;
                bad += m != 0;
                bad_q += mq != 0;
            } else {
                nring++;
            }
        }
    }
    printf("zones: %ld certain 1, %ld certain 0, %ld ring; %ld wrong (long double), %ld wrong "
           "(gn_ip_qset_mask), %ld edge directions outside their zone\n",
           n1, n0, nring, bad, bad_q, miss);
    CHECK_MSG(bad == 0, "%ld directions in a certain zone where the mask says otherwise", bad);
    CHECK_MSG(bad_q == 0, "%ld directions where gn_ip_qset_mask disagrees with its zone", bad_q);
    CHECK_MSG(miss == 0, "%ld directions 1e-6 rad inside a zone's edge fell outside it", miss);
    CHECK(n1 > 1000 && n0 > 1000 && nring > 1000);

    /* no zones without a support, or with a radius that is not a number */
    ip_qset q;
    memset(&q, 0, sizeof q);
    q.sc[2] = 1;
    gn_ip_sup_frame(q.sc, q.se1, q.se2);
    for (int k = 0; k < IP_NSUP; k++)
        q.sr[k] = 0.5f;
    double zin, zout;
    gn_ip_sup_zbounds(&q, &zin, &zout);
    CHECK(zin == HUGE_VAL && zout == -HUGE_VAL);
    q.son = 1;
    gn_ip_sup_zbounds(&q, &zin, &zout);
    CHECK(zin < 1 && zout > -1 && zout < zin);
    q.sr[7] = NAN;
    gn_ip_sup_zbounds(&q, &zin, &zout);
    CHECK(zin == HUGE_VAL && zout == -HUGE_VAL);
}

static void tables(void)
{
    gn_fit_data d;
    gn_walter_params p;
    gn_walter m;
    gn_interp *ip = tu_build_set("walter-iso", &d, &p, &m);
    if (!ip) {
        gn_fit_data_free(&d);
        return;
    }
    gn_bsdf_src src;
    gn_interp_src(ip, 90, &src);
    int res = 128;
    float *tab = malloc(2 * (size_t)res * res * sizeof *tab);
    CHECK(tab != NULL);
    static const double ths[4] = {0, 30, 60, 75};
    long zeroed = 0; /* transmission cells 0 in both, with a lit cell in their row */
    for (int k = 0; tab && k < 4; k++) {
        double t = ths[k] * M_PI / 180, i[3] = {sin(t), 0, cos(t)};
        CHECK(gn_interp_src_table(&src, i, res, tab) == 0);
        for (int h = 0; h < 2; h++) {
            double peak = 0, dpeak = 0, worst = 0, worst_rel = 0, lost = 0;
            for (int pass = 0; pass < 2; pass++)
                for (int a = 0; a < res; a++) {
                    int lit = 0, zero = 0;
                    for (int b = 0; b < res; b++) {
                        double dk[2];
                        gn_sc_square_to_disk((a + 0.5) / res, (b + 0.5) / res, dk);
                        double z = sqrt(fmax(0, 1 - dk[0] * dk[0] - dk[1] * dk[1]));
                        double ov[3] = {dk[0], dk[1], h ? -z : z};
                        /* src's frame is pab turned by 90°: v_pab = Rz(−90°)·v_src */
                        double ip3[3] = {i[1], -i[0], i[2]}, op3[3] = {ov[1], -ov[0], ov[2]};
                        double ref = z > 0 ? gn_ip_eval_fwd(ip, ip3, op3) : 0;
                        double got = tab[((size_t)h * res + a) * res + b];
                        if (pass == 0) {
                            peak = fmax(peak, ref);
                            dpeak = fmax(dpeak, ref * z);
                            continue;
                        }
                        double ex = fabs(got - ref) * z - 2e-6 * fabs(ref) * z;
                        worst = fmax(worst, ex / dpeak);
                        if (ref * z > 1e-2 * dpeak)
                            worst_rel = fmax(worst_rel, fabs(got - ref) / ref);
                        lit |= ref * z > 1e-3 * dpeak;
                        if (got == 0) /* a cell the table left out: the largest forward DSF */
                            lost = fmax(lost, ref * z / dpeak);
                        zero += z > 0 && ref == 0 && got == 0;
                    }
                    if (pass == 1 && h == 1 && lit)
                        zeroed += zero;
                }
            printf("θi %2.0f° %s: peak %.3g, worst DSF error %.3g of its peak, %.3g relative "
                   "above 1%%, largest DSF where the table is 0 %.3g of the peak\n",
                   ths[k], h ? "T" : "R", peak, worst, worst_rel, lost);
            CHECK(peak > 0);
            /* the tables are 0 nowhere the forward value is not (measured: 0 at all eight;
             * three rows cut from the support's bounding box leave 1.4e-5 at θi 0° T) */
            CHECK_MSG(lost < 1e-6,
                      "θi %g h %d: the table is 0 where the forward DSF is %.3g "
                      "of its peak",
                      ths[k], h, lost);
            CHECK_MSG(worst < 2e-4, "θi %g h %d: table vs forward: DSF error %.3g of its peak",
                      ths[k], h, worst);
            CHECK_MSG(worst_rel < 5e-3, "θi %g h %d: table vs forward: relative %.3g", ths[k], h,
                      worst_rel);
        }
    }
    printf("transmission cells zero in both in lit rows: %ld\n", zeroed);
    CHECK(zeroed > 100); /* the support is there and reaches the tables */
    free(tab);
    gn_interp_free(ip);
    gn_fit_data_free(&d);
}

int main(void)
{
    zones();
    tables();
    return check_done("test_t3speed_mask");
}
