/* test_interp_edge.c — the interpolant past the data's most grazing exit angle (issue 10:
 * no energy gained at grazing incidence). A Lambertian material (reflection kd = 0.7,
 * diffuse transmission kdt = 0.2, so R(θi) = 0.7 and T(θi) = 0.2 at every θi, by hand)
 * sampled by gn_fit_synth at θi 0–75° with exit directions only to θo 80°. Checked:
 *  - each measured DSF's edge is the smallest |cos θo| of its own samples (from the data),
 *    and the build's note gives it (80.0° for both parts);
 *  - past the edge the forward value never exceeds its value at the edge point of the
 *    same azimuth (computed here from the data's edge), and stays within 15 % of kd/π to
 *    θo 89.9° (the lobe fit's own error at the edge, where it has data on one side only,
 *    is 12.5 % with this seed: the cap holds that value);
 *  - the reciprocal R(θi) at θi 85° and 89° by a midpoint quadrature of gn_interp_eval
 *    (reflection there is carried by the reverse term, f̂ at a measured incidence with the
 *    exit direction past the edge) within 15 % of kd, and R + T ≤ 1; the same albedo from
 *    the slice cache (post/srccache.c, its tables made by gn_interp_src_table_map).
 *    Without the cap: R(85°) 1.14, R(89°) 4.1, f at θo 89.9° 27 × kd/π;
 *  - gn_interp_src_table's cells past the edge against the forward interpolation there;
 *  - the edge survives a save and load (the same values past it), and an edge out of
 *    range in a file (checksum made valid here) is refused, naming the byte offset. */
#include "check.h"
#include "internal.h"
#include "interp_tu.h"
#include "post.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define KD 0.7
#define KDT 0.2
#define TOMAX 80.0

static void dir_deg(double th, double ph, double v[3])
{
    double t = th * M_PI / 180, p = ph * M_PI / 180;
    v[0] = sin(t) * cos(p);
    v[1] = sin(t) * sin(p);
    v[2] = cos(t);
}

/* R and T of eval-by-pairs for light from i: midpoint rule uniform in |z| and φ
 * (dω = dz dφ), n × 2n cells per hemisphere. */
static void quad_albedo(const gn_interp *ip, const double i[3], int n, double *R, double *T)
{
    double r = 0, t = 0;
    for (int a = 0; a < n; a++)
        for (int b = 0; b < 2 * n; b++) {
            double z = (a + 0.5) / n, ph = M_PI * (b + 0.5) / n, s = sqrt(1 - z * z);
            double o[3] = {s * cos(ph), s * sin(ph), z}, w = z * (1.0 / n) * (M_PI / n);
            r += gn_interp_eval(ip, i, o) * w;
            o[2] = -z;
            t += gn_interp_eval(ip, i, o) * w;
        }
    *R = r;
    *T = t;
}

static uint64_t fnv1a(const unsigned char *p, size_t n)
{
    uint64_t h = 1469598103934665603ull;
    for (size_t k = 0; k < n; k++) {
        h ^= p[k];
        h *= 1099511628211ull;
    }
    return h;
}

int main(void)
{
    gn_walter_params p = {GN_MODEL_WALTER, KD, 0, 0.04, 0.1, 0.1, 0.1, 0, 0.04, 0.2, 1, 1.5, KDT};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    const double th[] = {0, 20, 40, 60, 75};
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_synth_spec sp = {th, NULL, 5, 3000, 0, 0, 3, TOMAX, 0, 0, 0, 7};
    CHECK(gn_fit_synth(&d, &m, &sp, &e) == 0 && gn_fit_data_weights(&d, 8, &e) == 0);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    gn_interp *ip = NULL;
    gn_interp_stats st;
    CHECK_MSG(gn_interp_build(&d, &o, &ip, &st, &e) == 0, "%s", e.msg);
    if (!ip)
        return check_done("test_interp_edge");
    /* the build says where the data end: the synthetic set's exit directions stop at 80° */
    int said = 0;
    for (int k = 0; k < st.nnotes; k++)
        said |= strstr(st.notes[k], "front: the data end at θo 80.0° (reflection), θo 80.0° "
                                    "(transmission)") != NULL;
    CHECK_MSG(said, "no note on the data's edge (%d notes)", st.nnotes);

    /* the data's edge per incidence and part, from the samples themselves */
    const ip_mesh *mf = &ip->side[0];
    CHECK(mf->present && mf->iso);
    int nmeas = 0;
    for (size_t v = 0; v < mf->nv; v++) {
        const ip_vert *x = &mf->v[v];
        if (x->kind != 0)
            continue;
        double thv = acos(x->d[2]) * 180 / M_PI;
        for (int part = 0; part < 2; part++) {
            double zmin = 1;
            for (size_t s = 0; s < d.n; s++) {
                const gn_fit_group *g = &d.groups[d.s[s].group];
                if (fabs(g->theta_i - thv) > 0.25 || (g->hemisphere == 't') != part ||
                    d.s[s].held || !isfinite(d.s[s].y))
                    continue;
                zmin = fmin(zmin, fabs(d.s[s].o[2]));
            }
            CHECK_MSG(zmin < cos(TOMAX * M_PI / 180) + 0.01, "θi %g part %d: data edge %g", thv,
                      part, zmin);
            CHECK_MSG(fabs(x->dsf[part].ze - zmin) < 1e-12, "θi %g part %d: ze %.15g, data %.15g",
                      thv, part, x->dsf[part].ze, zmin);
        }
        nmeas++;
    }
    CHECK(nmeas == 5);
    double ze = mf->v[1].dsf[0].ze, te = acos(ze) * 180 / M_PI;

    /* past the edge: at most the value at the edge, and near kd/π */
    double worst = 0;
    for (int a = 0; a < 3; a++) {
        double i[3];
        dir_deg(th[a + 1], 0, i);
        for (int ph = 0; ph < 360; ph += 30) {
            double oe[3];
            dir_deg(te, ph, oe);
            double fe = gn_ip_eval_fwd(ip, i, oe);
            for (double t = te + 0.5; t < 90; t += (t < 89 ? 1.5 : 0.3)) {
                double ov[3];
                dir_deg(t, ph, ov);
                double f = gn_ip_eval_fwd(ip, i, ov);
                CHECK_MSG(f <= fe * (1 + 1e-9) + 1e-15, "θi %g → (%g, %d): %g above the edge's %g",
                          th[a + 1], t, ph, f, fe);
                worst = fmax(worst, fabs(f / (KD / M_PI) - 1));
            }
        }
    }
    CHECK_MSG(worst < 0.15, "past the edge f/(kd/π) − 1 up to %g", worst);
    fprintf(stderr, "past the edge (θo > %.2f°): f within %.3f of kd/π\n", te, worst);

    /* energy at grazing incidence, by reciprocity */
    for (int k = 0; k < 2; k++) {
        double tg = k ? 89 : 85, i[3], R, T;
        dir_deg(tg, 0, i);
        quad_albedo(ip, i, 160, &R, &T);
        fprintf(stderr, "θi %g: R %.4f (kd %.2f) T %.4f (kdt %.2f)\n", tg, R, KD, T, KDT);
        CHECK_MSG(fabs(R / KD - 1) < 0.15, "θi %g: R %g against kd %g", tg, R, KD);
        CHECK_MSG(R + T <= 1, "θi %g: R + T = %g gains energy", tg, R + T);
    }

    /* the slice cache's tables (gn_interp_src_table_map) read the same energy */
    gn_bsdf_src src;
    gn_interp_src(ip, 0, &src);
    gn_src_cache *sc = NULL;
    CHECK_MSG(gn_src_cache_new(&src, 0.5, 128, 1u, 2, &sc, &e) == 0, "%s", e.msg);
    if (sc) {
        gn_bsdf_src cs;
        gn_src_cache_src(sc, &cs);
        for (int k = 0; k < 2; k++) {
            double tg = k ? 89 : 85, i[3], R, T;
            dir_deg(tg, 0, i);
            gn_src_albedo(&cs, i, 256, &R, &T);
            fprintf(stderr, "cache θi %g: R %.4f T %.4f\n", tg, R, T);
            CHECK_MSG(fabs(R / KD - 1) < 0.15, "cache θi %g: R %g against kd %g", tg, R, KD);
            CHECK_MSG(R + T <= 1, "cache θi %g: R + T = %g", tg, R + T);
        }
        gn_src_cache_free(sc);
    }

    /* a table's cells past the edge against the forward interpolation at their centres */
    {
        int res = 64;
        float *tab = malloc(2 * (size_t)res * res * sizeof *tab);
        double i[3];
        dir_deg(40, 0, i);
        CHECK(tab && gn_interp_src_table_map(&src, i, res, GN_TAB_EQUAL_AREA, tab) == 0);
        int n = 0;
        double wrel = 0;
        for (int a = 0; tab && a < res; a++)
            for (int b = 0; b < res; b++) {
                double c[3];
                gn_interp_table_cell(GN_TAB_EQUAL_AREA, res, a, b, c);
                if (!(c[2] < ze))
                    continue;
                double f = gn_ip_eval_fwd(ip, i, c), t = tab[(size_t)a * res + b];
                wrel = fmax(wrel, fabs(t - f) / f);
                n++;
            }
        CHECK_MSG(n > 100 && wrel < 2e-3, "%d cells past the edge, table vs forward up to %g", n,
                  wrel);
        fprintf(stderr, "table: %d cells past the edge, within %.2g of the forward value\n", n,
                wrel);
        free(tab);
    }

    /* the edge in the file */
    char path[] = "/tmp/gn_edge_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd >= 0)
        close(fd);
    CHECK_MSG(gn_interp_save(ip, path, &e) == 0, "%s", e.msg);
    gn_interp *lp = NULL;
    CHECK_MSG(gn_interp_load(path, &lp, &e) == 0, "%s", e.msg);
    if (lp) {
        int same = 1;
        for (int ph = 0; ph < 360; ph += 45) {
            double i[3], ov[3];
            dir_deg(30, 0, i);
            dir_deg(88, ph, ov);
            same &= gn_interp_eval(ip, i, ov) == gn_interp_eval(lp, i, ov);
        }
        CHECK_MSG(same, "loaded interpolant differs past the edge");
        gn_interp_free(lp);
    }
    FILE *f = fopen(path, "rb");
    unsigned char *b = NULL;
    long n = 0;
    if (f && fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) > 28 && fseek(f, 0, SEEK_SET) == 0 &&
        (b = malloc((size_t)n)) && fread(b, 1, (size_t)n, f) == (size_t)n) {
        /* the first measured vertex's reflection edge: its bytes, once in the file */
        unsigned char zb[8];
        memcpy(zb, &mf->v[0].dsf[0].ze, 8);
        long at = -1;
        int hits = 0;
        for (long k = 20; k + 8 <= n - 8; k++)
            if (memcmp(b + k, zb, 8) == 0)
                at = at < 0 ? k : at, hits++;
        CHECK_MSG(at > 0, "edge bytes not found in the file");
        if (at > 0) {
            double two = 2;
            memcpy(b + at, &two, 8);
            uint64_t h = fnv1a(b + 20, (size_t)n - 28);
            memcpy(b + n - 8, &h, 8);
            char bad[64];
            snprintf(bad, sizeof bad, "%s.bad", path);
            FILE *g = fopen(bad, "wb");
            CHECK(g && fwrite(b, 1, (size_t)n, g) == (size_t)n);
            if (g)
                fclose(g);
            gn_err_clear(&e);
            lp = NULL;
            char want[96];
            snprintf(want, sizeof want, "%s:%ld: data edge", bad, at);
            CHECK(gn_interp_load(bad, &lp, &e) == GN_EFORMAT && lp == NULL);
            CHECK_MSG(strstr(e.msg, want) && strstr(e.msg, "out of range"), "%s (want %s, %d hits)",
                      e.msg, want, hits);
            fprintf(stderr, "bad edge: %s\n", e.msg);
            unlink(bad);
        }
    }
    if (f)
        fclose(f);
    free(b);
    unlink(path);

    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return check_done("test_interp_edge");
}
