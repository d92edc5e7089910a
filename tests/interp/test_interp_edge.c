/* test_interp_edge.c — the interpolant past the data's most grazing exit angle (issue 10:
 * no energy gained at grazing incidence). A Lambertian material (reflection kd = 0.7,
 * diffuse transmission kdt = 0.2, so R(θi) = 0.7 and T(θi) = 0.2 at every θi, by hand)
 * sampled by gn_fit_synth at θi 0, 40, 75° with exit directions to θo 80° and at 20, 60°
 * to 76°, and the same set mirrored to light from the back. Checked:
 *  - each measured DSF's edge is the smallest |cos θo| of its own samples (from the data),
 *    the build's note gives the range, and a query between incidences blends the edge
 *    angles with its weights (θi 30°: the mean of 20°'s and 40°'s, computed here), an
 *    incidence past the measured range keeps its vertex's edge;
 *  - past the edge, in reflection and transmission, the forward value never exceeds its
 *    value at the edge point of the same azimuth, and stays within 15 % of kd/π (kdt/π) to
 *    θo 89.9° (the lobe fit's own error at the edge, where it has data on one side only,
 *    is 12.5 % with this seed: the cap holds that value);
 *  - the reciprocal R(θi) and T(θi) at θi 85° and 89° by a midpoint quadrature of
 *    gn_interp_eval (reflection there is carried by the reverse term: f̂ at a measured
 *    incidence with the exit direction past the edge) within 15 % of kd and kdt, and
 *    R + T ≤ 1; the same albedo from the slice cache (post/srccache.c, whose tables come
 *    from gn_interp_src_table_map). Without the cap: R(85°) 1.14, R(89°) 4.1, f at θo
 *    89.9° 27 × kd/π;
 *  - gn_interp_src_table_map's cells past the edge, both out hemispheres, for light from
 *    the front and (mirrored set) from the back, a source rotated 37° and φi 70°, against
 *    the forward interpolation at their centres, and the same on a peaked (GGX) material
 *    whose edge values vary with azimuth; the cap must bind on many of them (the uncapped
 *    lobe sum there is larger);
 *  - the mirrored interpolant gives the mirrored values past the edge;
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
#define TOMAX 80.0  /* θi 0, 40, 75 */
#define TOMAX2 76.0 /* θi 20, 60 */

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

/* The smallest |cos θo| of the usable samples of incidence θv (front-side degrees) and
 * part, straight from the data. */
static double data_edge(const gn_fit_data *d, double thv, int part)
{
    double zmin = 1;
    for (size_t s = 0; s < d->n; s++) {
        const gn_fit_group *g = &d->groups[d->s[s].group];
        double tg = g->theta_i > 90 ? 180 - g->theta_i : g->theta_i;
        if (fabs(tg - thv) > 0.25 || (g->hemisphere == 't') != part || d->s[s].held ||
            !isfinite(d->s[s].y))
            continue;
        zmin = fmin(zmin, fabs(d->s[s].o[2]));
    }
    return zmin;
}

/* Cells past the query's edge in the two out hemispheres of a rotated source's table at
 * src-frame incidence i, against the forward interpolation at their centres; *bind counts
 * the cells where the cap binds (the query's own lobe sum ÷ |cos θo| is larger there). */
static void table_check(const gn_interp *ip, double rot, const double i[3], int *n, int *bind,
                        double *wrel)
{
    gn_bsdf_src src;
    gn_interp_src(ip, rot, &src);
    int res = 64;
    float *tab = malloc(2 * (size_t)res * res * sizeof *tab);
    CHECK(tab && gn_interp_src_table_map(&src, i, res, GN_TAB_EQUAL_AREA, tab) == 0);
    double c = cos(rot * M_PI / 180), sn = sin(rot * M_PI / 180);
    double ip3[3] = {c * i[0] + sn * i[1], -sn * i[0] + c * i[1], i[2]}, ii[3];
    int side = gn_ip_map(ip, ip3, NULL, ii, NULL);
    ip_qset q[2];
    memset(q, 0, sizeof q);
    for (int part = 0; part < 2; part++)
        CHECK(gn_ip_query(&ip->side[side], ii, part, NULL, &q[part]) == 0);
    for (int h = 0; tab && h < 2; h++)
        for (int a = 0; a < res; a++)
            for (int b = 0; b < res; b++) {
                double v[3];
                gn_interp_table_cell(GN_TAB_EQUAL_AREA, res, a, b, v);
                int part = (h == 1) != (side != 0);
                if (!(v[2] < q[part].ze))
                    continue;
                if (h)
                    v[2] = -v[2];
                double o[3] = {c * v[0] + sn * v[1], -sn * v[0] + c * v[1], v[2]};
                double f = gn_ip_eval_fwd(ip, ip3, o), t = tab[(size_t)(h * res + a) * res + b];
                double oi[3], om[3];
                gn_ip_map(ip, ip3, o, oi, om);
                double raw = gn_ip_qset_eval(&q[part], om) / fabs(om[2]);
                *bind += f < raw * (1 - 1e-9);
                *wrel = fmax(*wrel, fabs(t - f) / f);
                (*n)++;
            }
    gn_ip_qset_free(&q[0]);
    gn_ip_qset_free(&q[1]);
    free(tab);
}

int main(void)
{
    gn_walter_params p = {GN_MODEL_WALTER, KD, 0, 0.04, 0.1, 0.1, 0.1, 0, 0.04, 0.2, 1, 1.5, KDT};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    const double tha[] = {0, 40, 75}, thb[] = {20, 60}, th[] = {0, 20, 40, 60, 75};
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_synth_spec sa = {tha, NULL, 3, 3000, 0, 0, 3, TOMAX, 0, 0, 0, 7};
    gn_fit_synth_spec sb = {thb, NULL, 2, 3000, 0, 0, 3, TOMAX2, 0, 0, 0, 8};
    CHECK(gn_fit_synth(&d, &m, &sa, &e) == 0 && gn_fit_synth(&d, &m, &sb, &e) == 0 &&
          gn_fit_data_weights(&d, 8, &e) == 0);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    gn_interp *ip = NULL;
    gn_interp_stats st;
    CHECK_MSG(gn_interp_build(&d, &o, &ip, &st, &e) == 0, "%s", e.msg);
    /* the same set lit from the back: every direction's z negated, θi → 180° − θi */
    gn_fit_data db = d; /* the counts; its own arrays below */
    db.s = malloc(d.n * sizeof *db.s);
    db.groups = malloc(d.ngroups * sizeof *db.groups);
    gn_interp *ipb = NULL;
    if (db.s && db.groups) {
        memcpy(db.s, d.s, d.n * sizeof *db.s);
        memcpy(db.groups, d.groups, d.ngroups * sizeof *db.groups);
        for (size_t k = 0; k < d.n; k++)
            db.s[k].i[2] = -db.s[k].i[2], db.s[k].o[2] = -db.s[k].o[2];
        for (size_t g = 0; g < d.ngroups; g++)
            db.groups[g].theta_i = 180 - db.groups[g].theta_i;
        CHECK_MSG(gn_interp_build(&db, &o, &ipb, NULL, &e) == 0, "%s", e.msg);
    }
    if (!ip || !ipb)
        return check_done("test_interp_edge");

    /* the build says where the data end */
    int said = 0;
    for (int k = 0; k < st.nnotes; k++)
        said |= strstr(st.notes[k], "front: the data end at θo 76.0–80.0° (reflection), θo "
                                    "76.0–80.0° (transmission)") != NULL;
    CHECK_MSG(said, "no note on the data's edge (%d notes)", st.nnotes);

    /* the data's edge per incidence and part, from the samples themselves */
    const ip_mesh *mf = &ip->side[0];
    CHECK(mf->present && mf->iso && !ip->side[1].present && ipb->side[1].present);
    double tedge[5][2]; /* per th[], degrees */
    int nmeas = 0;
    for (size_t v = 0; v < mf->nv; v++) {
        const ip_vert *x = &mf->v[v];
        if (x->kind != 0)
            continue;
        double thv = acos(x->d[2]) * 180 / M_PI;
        int k = 0;
        while (k < 5 && fabs(th[k] - thv) > 0.25)
            k++;
        CHECK_MSG(k < 5, "vertex at θ %g", thv);
        for (int part = 0; part < 2 && k < 5; part++) {
            double zmin = data_edge(&d, thv, part);
            double want = cos((k == 1 || k == 3 ? TOMAX2 : TOMAX) * M_PI / 180);
            CHECK_MSG(zmin < want + 0.01, "θi %g part %d: data edge %g", thv, part, zmin);
            CHECK_MSG(fabs(x->dsf[part].ze - zmin) < 1e-12, "θi %g part %d: ze %.15g, data %.15g",
                      thv, part, x->dsf[part].ze, zmin);
            tedge[k][part] = acos(zmin) * 180 / M_PI;
        }
        nmeas++;
    }
    CHECK(nmeas == 5);
    if (nmeas != 5)
        return check_done("test_interp_edge");
    /* a query's edge: θi 30° is halfway between 20° and 40° on the chain; 85° is carried
     * from 75° */
    for (int part = 0; part < 2; part++) {
        static const double tq[2] = {30, 85};
        double want[2] = {cos(0.5 * (tedge[1][part] + tedge[2][part]) * M_PI / 180),
                          cos(tedge[4][part] * M_PI / 180)};
        for (int k = 0; k < 2; k++) {
            double i[3];
            dir_deg(tq[k], 0, i);
            ip_qset q;
            memset(&q, 0, sizeof q);
            CHECK(gn_ip_query(mf, i, part, NULL, &q) == 0);
            CHECK_MSG(fabs(q.ze - want[k]) < 1e-9, "θi %g part %d: query edge %.12g, want %.12g",
                      tq[k], part, q.ze, want[k]);
            gn_ip_qset_free(&q);
        }
    }

    /* past the edge: at most the value at the edge, and near kd/π (kdt/π) */
    double worst[2] = {0, 0};
    for (int a = 1; a < 4; a++) {
        double i[3];
        dir_deg(th[a], 0, i);
        for (int part = 0; part < 2; part++)
            for (int ph = 0; ph < 360; ph += 30) {
                double oe[3], te = tedge[a][part], sg = part ? -1 : 1;
                dir_deg(te, ph, oe);
                oe[2] *= sg;
                double fe = gn_ip_eval_fwd(ip, i, oe);
                for (double t = te + 0.5; t < 90; t += (t < 89 ? 1.5 : 0.3)) {
                    double ov[3];
                    dir_deg(t, ph, ov);
                    ov[2] *= sg;
                    double f = gn_ip_eval_fwd(ip, i, ov);
                    CHECK_MSG(f <= fe * (1 + 1e-9) + 1e-15,
                              "θi %g → (%g, %d) part %d: %g above the edge's %g", th[a], t, ph,
                              part, f, fe);
                    worst[part] = fmax(worst[part], fabs(f / ((part ? KDT : KD) / M_PI) - 1));
                }
            }
    }
    CHECK_MSG(worst[0] < 0.15 && worst[1] < 0.15, "past the edge f/(k/π) − 1 up to %g, %g",
              worst[0], worst[1]);
    fprintf(stderr, "past the edge: f within %.3f of kd/π, %.3f of kdt/π\n", worst[0], worst[1]);

    /* energy at grazing incidence, by reciprocity */
    for (int k = 0; k < 2; k++) {
        double tg = k ? 89 : 85, i[3], R, T;
        dir_deg(tg, 0, i);
        quad_albedo(ip, i, 160, &R, &T);
        fprintf(stderr, "θi %g: R %.4f (kd %.2f) T %.4f (kdt %.2f)\n", tg, R, KD, T, KDT);
        CHECK_MSG(fabs(R / KD - 1) < 0.15, "θi %g: R %g against kd %g", tg, R, KD);
        CHECK_MSG(fabs(T / KDT - 1) < 0.15, "θi %g: T %g against kdt %g", tg, T, KDT);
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
            CHECK_MSG(fabs(T / KDT - 1) < 0.15, "cache θi %g: T %g against kdt %g", tg, T, KDT);
            CHECK_MSG(R + T <= 1, "cache θi %g: R + T = %g", tg, R + T);
        }
        gn_src_cache_free(sc);
    }

    /* tables past the edge: front and back light, both out hemispheres, a rotated source */
    for (int back = 0; back < 2; back++) {
        double i[3];
        dir_deg(40, 70, i);
        if (back)
            i[2] = -i[2];
        int n = 0, bind = 0;
        double wrel = 0;
        table_check(back ? ipb : ip, 37, i, &n, &bind, &wrel);
        CHECK_MSG(n > 800 && bind > n / 2 && wrel < 2e-3,
                  "%s: %d cells past the edge (cap binding on %d), table vs forward up to %g",
                  back ? "back" : "front", n, bind, wrel);
        fprintf(stderr, "table (%s): %d cells past the edge, cap binding on %d, within %.2g\n",
                back ? "back" : "front", n, bind, wrel);
    }

    /* the same on a peaked material (GGX α 0.25 + Lambert, θi 0–75° to θo 80°), whose edge
     * values vary with azimuth: a cap read at the wrong azimuth would show; θi 70° lies
     * between the measured 60° and 75° */
    {
        gn_walter_params pg = {
            GN_MODEL_WALTER, 0.1, 0.9, 0.04, 0.25, 0.25, 0.25, 0, 0.04, 0.2, 1, 1.5, 0.1};
        gn_walter mg;
        const double thg[] = {0, 30, 60, 75};
        gn_fit_data dg;
        gn_fit_data_init(&dg);
        gn_fit_synth_spec sg = {thg, NULL, 4, 3000, 1500, 20, 3, TOMAX, 0, 0, 0, 9};
        gn_interp *ipg = NULL;
        CHECK(gn_walter_init(&mg, &pg, &e) == 0 && gn_fit_synth(&dg, &mg, &sg, &e) == 0 &&
              gn_fit_data_weights(&dg, 8, &e) == 0);
        CHECK_MSG(gn_interp_build(&dg, &o, &ipg, NULL, &e) == 0, "%s", e.msg);
        for (int k = 0; ipg && k < 2; k++) {
            double i[3];
            dir_deg(k ? 60 : 70, 70, i);
            int n = 0, bind = 0;
            double wrel = 0;
            table_check(ipg, 37, i, &n, &bind, &wrel);
            CHECK_MSG(n > 800 && bind > n / 10 && wrel < 2e-3,
                      "GGX θi %d: %d cells past the edge (cap binding on %d), table vs forward up "
                      "to %g",
                      k ? 60 : 70, n, bind, wrel);
            fprintf(stderr,
                    "table (GGX θi %d): %d cells past the edge, cap binding on %d, within "
                    "%.2g\n",
                    k ? 60 : 70, n, bind, wrel);
        }
        gn_interp_free(ipg);
        gn_fit_data_free(&dg);
    }

    /* the back side is the front mirrored, past the edge too */
    {
        double wr = 0;
        for (int k = 0; k < 40; k++) {
            double i[3], ov[3];
            dir_deg(10 + 2 * k, 0, i);
            dir_deg(77 + 0.3 * k, 17 * k, ov);
            if (k & 1)
                ov[2] = -ov[2];
            double f = gn_interp_eval(ip, i, ov);
            i[2] = -i[2], ov[2] = -ov[2];
            double g = gn_interp_eval(ipb, i, ov);
            wr = fmax(wr, fabs(g - f) / f);
        }
        CHECK_MSG(wr < 1e-9, "mirrored interpolant differs by %g", wr);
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
        /* the first vertex's reflection edge: the first place its bytes occur */
        unsigned char zb[8];
        memcpy(zb, &mf->v[0].dsf[0].ze, 8);
        long at = -1;
        for (long k = 20; k + 8 <= n - 8 && at < 0; k++)
            if (memcmp(b + k, zb, 8) == 0)
                at = k;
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
            char want[256];
            snprintf(want, sizeof want,
                     "%s:%ld: data edge (|cos θo|) 2 of vertex 0, reflection, out of range", bad,
                     at);
            CHECK(gn_interp_load(bad, &lp, &e) == GN_EFORMAT && lp == NULL);
            CHECK_MSG(strstr(e.msg, want), "%s (want %s)", e.msg, want);
            fprintf(stderr, "bad edge: %s\n", e.msg);
            unlink(bad);
        }
    }
    if (f)
        fclose(f);
    free(b);
    unlink(path);

    gn_interp_free(ip);
    gn_interp_free(ipb);
    free(db.s);
    free(db.groups);
    gn_fit_data_free(&d);
    return check_done("test_interp_edge");
}
