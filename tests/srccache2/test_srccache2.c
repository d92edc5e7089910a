/* test_srccache2.c — the anisotropic slice cache (post/srccache2.c). A synthetic
 * anisotropic material (GGX reflection αx 0.08 × αy 0.25, Lambert, Lambert transmission)
 * sampled noise-free by gn_fit_synth at 13 incidences (normal, six azimuths at 20°, six
 * staggered at 40°) and interpolated. Checked:
 *  - at the nodes (i a node direction on the 8² Shirley–Chiu grid, o a 96² table cell centre):
 *    transmission (forward only) against the forward interpolation gn_ip_eval_fwd, which
 *    the tables do not use (they scatter lobes onto cells): within 1e-3 of the largest of
 *    the slice's sampled values (interp.h: a cell can lack a few 1e-4 of the peak, the
 *    1e-4-per-lobe cut, and float; measured 3.3e-4);
 *  - i and o both nodes, reflection: against gn_interp_eval (both terms read at a node, o
 *    on a cell edge: bilinear between cell centres only): rel RMS ≤ 0.03 (measured 0.013);
 *  - random reflection pairs with θ ≤ 45° (between nodes): rel RMS against gn_interp_eval
 *    ≤ 0.08 (measured 0.043), and the advected cache better than the plain
 *    (GN_SC2_PLAIN) one (measured 0.33);
 *  - eval(i, o) and eval(o, i) bitwise equal, and slice_eval equal to eval bitwise;
 *  - through the slice_eval fallback (the model as a gn_walter_src) against the reference
 *    model ref_f (tests/bsdf/bsdf_ref.h, independent of bsdf/ and post/): R rel RMS ≤ 0.10
 *    (measured 0.062 on an 8² grid of 64² tables), T (Lambert) ≤ 0.01. */
#include "../bsdf/bsdf_ref.h"
#include "check.h"
#include "interp.h"
#include "post.h"

#include <math.h>
#include <string.h>

/* The as-built (not symmetrised) interpolation, interp/internal.h; unit vectors. */
double gn_ip_eval_fwd(const gn_interp *ip, const double iu[3], const double ou[3]);

static uint64_t rng(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return *s >> 11;
}

static double u01(uint64_t *s)
{
    return (double)rng(s) * 0x1.0p-53;
}

/* Uniform in solid angle with z in [zmin, 1] on a side. */
static void rand_dir(uint64_t *s, double zmin, int side, double v[3])
{
    double z = zmin + (1 - zmin) * u01(s), ph = 2 * M_PI * u01(s);
    v[0] = sqrt(1 - z * z) * cos(ph);
    v[1] = sqrt(1 - z * z) * sin(ph);
    v[2] = side ? -z : z;
}

static int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

/* A node's direction as the cache defines it: the square corner (a/n, b/n). */
static void node(int n, int a, int b, double d[3])
{
    double p[2];
    gn_sc_square_to_disk((double)a / n, (double)b / n, p);
    double r = hypot(p[0], p[1]);
    if (r > cos(1e-6)) {
        p[0] *= cos(1e-6) / r;
        p[1] *= cos(1e-6) / r;
    }
    d[0] = p[0];
    d[1] = p[1];
    d[2] = sqrt(fmax(0, 1 - p[0] * p[0] - p[1] * p[1]));
}

typedef struct acc {
    double se, sy;
    size_t n;
} acc;

static void add(acc *a, double f, double y)
{
    a->se += (f - y) * (f - y);
    a->sy += y * y;
    a->n++;
}

static double rel(const acc *a)
{
    return a->sy > 0 ? sqrt(a->se / a->sy) : INFINITY;
}

#define NODES 8
#define RES 96

int main(void)
{
    gn_walter_params p = {GN_MODEL_ANISO, 0.05, 0.9, 0.04, 0.1, 0.08, 0.25, 0,
                          0.04,           0.1,  1,   1.5,  0.1};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_walter_init(&m, &p, &e) == 0, "%s", e.msg);
    const double th[] = {0, 20, 20, 20, 20, 20, 20, 40, 40, 40, 40, 40, 40};
    const double ph[] = {0, 0, 60, 120, 180, 240, 300, 30, 90, 150, 210, 270, 330};
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_synth_spec sp = {th, ph, 13, 1500, 800, 15, 3, 88, 0, 0, 0, 5};
    CHECK(gn_fit_synth(&d, &m, &sp, &e) == 0 && gn_fit_data_weights(&d, 8, &e) == 0);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    gn_interp *ip = NULL;
    int rc = gn_interp_build(&d, &o, &ip, NULL, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    if (rc)
        return check_done("test_srccache2");
    CHECK(gn_interp_symmetry(ip) == GN_SYM_ANISO);
    CHECK(gn_interp_parts(ip) == ((1u << GN_PART_RF) | (1u << GN_PART_TF)));

    gn_bsdf_src isrc, csrc, psrc;
    gn_interp_src(ip, 0, &isrc);
    gn_src_cache2 *c = NULL, *pc = NULL;
    CHECK_MSG(gn_src_cache2_new(&isrc, NODES, RES, 1u, 0, 2, &c, &e) == 0, "%s", e.msg);
    CHECK_MSG(gn_src_cache2_new(&isrc, NODES, RES, 1u, GN_SC2_PLAIN, 2, &pc, &e) == 0, "%s", e.msg);
    if (!c || !pc)
        return check_done("test_srccache2");
    CHECK(gn_src_cache2_bytes(c) >= (NODES + 1) * (NODES + 1) * 2 * RES * RES * sizeof(float));
    gn_src_cache2_src(c, &csrc);
    gn_src_cache2_src(pc, &psrc);

    /* at the nodes, transmission (forward only) at table cell centres */
    uint64_t s = 11;
    double worst = 0;
    int nt = 0;
    for (int k = 0; k < 40; k++) {
        int a = 1 + (int)(rng(&s) % 7), b = 1 + (int)(rng(&s) % 7);
        double i[3];
        node(NODES, a, b, i);
        double peak = 0, fo[8], fc[8];
        for (int q = 0; q < 8; q++) {
            int ca = (int)(rng(&s) % RES), cb = (int)(rng(&s) % RES);
            double dd[2];
            gn_sc_square_to_disk((ca + 0.5) / RES, (cb + 0.5) / RES, dd);
            double ov[3] = {dd[0], dd[1], -sqrt(fmax(0, 1 - dd[0] * dd[0] - dd[1] * dd[1]))};
            fo[q] = gn_ip_eval_fwd(ip, i, ov);
            fc[q] = csrc.eval(csrc.ctx, i, ov);
            peak = fmax(peak, fo[q]);
        }
        for (int q = 0; q < 8; q++) {
            worst = fmax(worst, fabs(fc[q] - fo[q]) / peak);
            nt++;
        }
    }
    fprintf(stderr, "nodes, transmission at cell centres: %d pairs, worst |Δ|/peak %.2e\n", nt,
            worst);
    CHECK_MSG(worst <= 1e-3, "worst %.3e", worst);

    /* i and o both nodes, reflection */
    acc an = {0};
    for (int k = 0; k < 1000; k++) {
        double i[3], v[3];
        node(NODES, 1 + (int)(rng(&s) % 7), 1 + (int)(rng(&s) % 7), i);
        node(NODES, 1 + (int)(rng(&s) % 7), 1 + (int)(rng(&s) % 7), v);
        add(&an, csrc.eval(csrc.ctx, i, v), gn_interp_eval(ip, i, v));
    }
    fprintf(stderr, "nodes, reflection: rel RMS %.4f\n", rel(&an));
    CHECK_MSG(rel(&an) <= 0.03, "%.4f", rel(&an));

    /* random reflection pairs between the nodes; reciprocity */
    acc ar = {0}, ap = {0};
    int bad = 0, sbad = 0, nz = 0;
    double zmin = cos(45 * M_PI / 180);
    for (int k = 0; k < 2000; k++) {
        double i[3], v[3];
        rand_dir(&s, zmin, 0, i);
        rand_dir(&s, zmin, 0, v);
        double y = gn_interp_eval(ip, i, v);
        double f = csrc.eval(csrc.ctx, i, v), g = csrc.eval(csrc.ctx, v, i);
        add(&ar, f, y);
        add(&ap, psrc.eval(psrc.ctx, i, v), y);
        bad += !same_bits(f, g);
        nz += f > 0;
        void *sl = csrc.slice_new(csrc.ctx, i);
        if (sl) {
            sbad += !same_bits(csrc.slice_eval(sl, v), f);
            csrc.slice_free(sl);
        } else {
            sbad++;
        }
    }
    fprintf(stderr, "random pairs: advected rel RMS %.4f, plain %.4f\n", rel(&ar), rel(&ap));
    CHECK_MSG(rel(&ar) <= 0.08, "%.4f", rel(&ar));
    CHECK_MSG(rel(&ar) < rel(&ap), "advected %.4f plain %.4f", rel(&ar), rel(&ap));
    CHECK_MSG(bad == 0 && sbad == 0 && nz > 1950, "bad %d slice %d nonzero %d", bad, sbad, nz);
    gn_src_cache2_free(pc);
    gn_src_cache2_free(c);
    gn_interp_free(ip);
    gn_fit_data_free(&d);

    /* the fallback (slice_eval per cell) on the model itself, against the reference */
    gn_bsdf_src ws;
    gn_walter_src(&m, &ws);
    CHECK_MSG(gn_src_cache2_new(&ws, 8, 64, 3u, 0, 2, &c, &e) == 0, "%s", e.msg);
    if (c) {
        gn_src_cache2_src(c, &csrc);
        acc aw = {0}, at = {0};
        for (int k = 0; k < 4000; k++) {
            double i[3], v[3], t[3];
            rand_dir(&s, zmin, (int)(k & 1), i);
            rand_dir(&s, zmin, (int)(k & 1), v);
            rand_dir(&s, zmin, !(k & 1), t);
            add(&aw, csrc.eval(csrc.ctx, i, v), (double)ref_f(&p, i, v));
            add(&at, csrc.eval(csrc.ctx, i, t), (double)ref_f(&p, i, t));
        }
        fprintf(stderr, "model through the fallback: R rel RMS %.4f, T %.4f\n", rel(&aw), rel(&at));
        CHECK_MSG(rel(&aw) <= 0.10, "%.4f", rel(&aw));
        CHECK_MSG(rel(&at) <= 0.01, "%.4f", rel(&at));
        gn_src_cache2_free(c);
    }
    return check_done("test_srccache2");
}
