/* test_interp_mesh.c — the incident mesh: spherical Delaunay counts derived by hand for
 * small hand-made sets (hexagon + centre: V 7, h 6, E 12, T 6; square + centre: V 5, E 8,
 * T 4; two rings), the same through gn_interp_build with its symmetry copies
 * (one quadrant at θ 30° → 8 ring vertices + the pole: E 16, T 8), and the degenerate sets
 * real plans give — one incident direction, all φ equal, one plane, near duplicates —
 * each of which must give a usable interpolant (finite, positive at the specular peak,
 * albedo in range) and the right symmetry. */
#include "check.h"
#include "interp_tu.h"
#include "internal.h"

static void ring(double (*p)[3], int *n, double th, double ph0, int k)
{
    for (int j = 0; j < k; j++)
        gn_dir_from_pab(th, ph0 + 360.0 * j / k, p[(*n)++]);
}

static void counts(double (*p)[3], int n, size_t V, size_t E, size_t T, size_t H)
{
    ip_mesh m;
    memset(&m, 0, sizeof m);
    m.nv = (size_t)n;
    CHECK(gn_ip_delaunay((const double(*)[3])p, (size_t)n, &m.tri, &m.ntri) == 0);
    int ok = 0;
    size_t h = 0;
    CHECK(gn_ip_mesh_edges(&m, &ok, &h) == 0);
    CHECK_MSG(m.nv == V && m.ne == E && m.ntri == T && h == H && ok,
              "V %zu E %zu T %zu h %zu ok %d, expected %zu %zu %zu %zu", m.nv, m.ne, m.ntri, h, ok,
              V, E, T, H);
    free(m.tri);
    free(m.tri_e);
    free(m.e);
    free(m.bnd);
}

/* Build from a synthetic walter-iso-like material on the incidences; check symmetry and
 * counts (0 = don't check), and that the interpolant is usable. */
static gn_interp *build(const double *th, const double *ph, int n, gn_isym want, size_t nin,
                        size_t V, size_t E, size_t T, gn_interp_stats *st)
{
    gn_walter_params p = {
        GN_MODEL_WALTER, 0.02, 0.9, 0.04, 0.1, 0.1, 0.1, 0.85, 0.04, 0.2, 1.0, 1.5, 0.0};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    gn_fit_data d;
    gn_fit_data_init(&d);
    CHECK(tu_synth(&d, &m, th, ph, n, 800, 300, &e) == 0);
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = 2;
    gn_interp *ip = NULL;
    int rc = gn_interp_build(&d, &o, &ip, st, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    gn_fit_data_free(&d);
    if (rc)
        return NULL;
    CHECK_MSG(st->symmetry == want, "symmetry %s, expected %s", gn_symmetry_name(st->symmetry),
              gn_symmetry_name(want));
    if (nin)
        CHECK_MSG(st->nincident == nin, "%zu incidences, expected %zu", st->nincident, nin);
    if (V)
        CHECK_MSG(st->nvertices == V && st->nedges == E && st->ntriangles == T,
                  "V %zu E %zu T %zu, expected %zu %zu %zu", st->nvertices, st->nedges,
                  st->ntriangles, V, E, T);
    /* usable: at a few incidences the value at the mirror direction is finite and above the
     * diffuse level, the albedo in (0, 1] */
    for (double t = 0; t <= 80; t += 20)
        for (double q = 0; q < 360; q += 90) {
            double i[3], o2[3];
            gn_dir_from_pab(t, q, i);
            o2[0] = -i[0], o2[1] = -i[1], o2[2] = i[2];
            double f = gn_interp_eval(ip, i, o2), R, Tt;
            gn_interp_albedo(ip, i, &R, &Tt);
            CHECK_MSG(isfinite(f) && f > 0.05, "θ %g φ %g: f(mirror) %g", t, q, f);
            CHECK_MSG(R > 0.01 && R < 1 && Tt > 0.2 && R + Tt < 1.05, "θ %g: R %g T %g", t, R, Tt);
        }
    return ip;
}

int main(void)
{
    double p[64][3];
    int n = 0;
    /* hexagon + centre: V 7, h 6 → T = 2·7 − 2 − 6 = 6, E = 3·7 − 3 − 6 = 12 */
    gn_dir_from_pab(0, 0, p[n++]);
    ring(p, &n, 30, 0, 6);
    counts(p, n, 7, 12, 6, 6);
    /* square + centre (four cocircular points): V 5, h 4 → T 4, E 8 */
    n = 0;
    gn_dir_from_pab(0, 0, p[n++]);
    ring(p, &n, 40, 0, 4);
    counts(p, n, 5, 8, 4, 4);
    /* centre, 6 at 20°, 6 staggered at 40°: V 13, h 6 → T 18, E 30 */
    n = 0;
    gn_dir_from_pab(0, 0, p[n++]);
    ring(p, &n, 20, 0, 6);
    ring(p, &n, 40, 30, 6);
    counts(p, n, 13, 30, 18, 6);
    /* a cap off the pole (no centre): 5 at 30° φ 0…80 and 2 at 60° (φ 10, 70): the three
     * inner 30° points lie beyond the chord of the arc's ends (the arc bulges away from the
     * pole), inside the hull → h 4, T = 14 − 2 − 4 = 8, E = 21 − 3 − 4 = 14 */
    n = 0;
    for (int k = 0; k < 5; k++)
        gn_dir_from_pab(30, 20.0 * k, p[n++]);
    gn_dir_from_pab(60, 10, p[n++]);
    gn_dir_from_pab(60, 70, p[n++]);
    counts(p, n, 7, 14, 8, 4);
    /* fewer than three points, or all on one great circle: refused */
    {
        int(*tri)[3];
        size_t nt;
        double q[4][3];
        gn_dir_from_pab(0, 0, q[0]);
        gn_dir_from_pab(30, 0, q[1]);
        gn_dir_from_pab(60, 180, q[2]);
        CHECK(gn_ip_delaunay((const double(*)[3])q, 2, &tri, &nt) == GN_EINVAL);
        CHECK(gn_ip_delaunay((const double(*)[3])q, 3, &tri, &nt) == GN_EINVAL);
    }

    gn_interp_stats st;
    gn_interp *ip;
    /* hexagon + centre as measured incidences: anisotropic, V 7 E 12 T 6 */
    {
        double th[7] = {0, 30, 30, 30, 30, 30, 30}, ph[7] = {0, 0, 60, 120, 180, 240, 300};
        ip = build(th, ph, 7, GN_SYM_ANISO, 7, 7, 12, 6, &st);
        CHECK(st.synthesized_normal == 0);
        gn_interp_free(ip);
    }
    /* one quadrant at 30° (φ 0, 45, 90) + normal: quadrilateral; copies at 135 … 315 →
     * V 9, h 8 → E 16, T 8 */
    {
        double th[4] = {0, 30, 30, 30}, ph[4] = {0, 0, 45, 90};
        ip = build(th, ph, 4, GN_SYM_QUAD, 4, 9, 16, 8, &st);
        gn_interp_free(ip);
    }
    /* two adjacent quadrants without normal: bilateral, the pole synthesised;
     * φ 0, 60, 120, 180 at 30° + mirrors 240, 300 + pole: V 7 E 12 T 6 */
    {
        double th[4] = {30, 30, 30, 30}, ph[4] = {0, 60, 120, 180};
        ip = build(th, ph, 4, GN_SYM_BILAT, 4, 7, 12, 6, &st);
        CHECK(st.synthesized_normal == 1);
        gn_interp_free(ip);
    }
    /* a single incident direction: isotropic, normal synthesised → a chain of 2 */
    {
        double th[1] = {35};
        ip = build(th, NULL, 1, GN_SYM_ISO, 1, 2, 1, 0, &st);
        CHECK(st.synthesized_normal == 1);
        gn_interp_free(ip);
    }
    /* all φ equal (not 0): isotropic chain 0 … 75 */
    {
        double th[4] = {0, 25, 50, 75}, ph[4] = {40, 40, 40, 40};
        ip = build(th, ph, 4, GN_SYM_ISO, 4, 4, 3, 0, &st);
        gn_interp_free(ip);
    }
    /* near duplicates (0.2° apart) merged; one plane (φ 0 and 180) treated as isotropic */
    {
        double th[5] = {0, 30, 30.2, 60, 45}, ph[5] = {0, 0, 0, 180, 180};
        ip = build(th, ph, 5, GN_SYM_ISO, 4, 4, 3, 0, &st);
        int merged = 0;
        for (int k = 0; k < st.nnotes; k++)
            merged |= strstr(st.notes[k], "merged") != NULL;
        CHECK(merged);
        gn_interp_free(ip);
    }
    /* light from the back: the same set mirrored (z → −z for every direction, θ → 180 − θ)
     * gives the mirrored interpolant, parts rb/tb, and a grazing cull is noted */
    {
        gn_walter_params p = {
            GN_MODEL_WALTER, 0.02, 0.9, 0.04, 0.1, 0.1, 0.1, 0.85, 0.04, 0.2, 1.0, 1.5, 0.0};
        gn_walter m;
        gn_err e;
        gn_err_clear(&e);
        CHECK(gn_walter_init(&m, &p, &e) == 0);
        double th[3] = {0, 30, 60};
        gn_fit_data a, b;
        gn_fit_data_init(&a);
        gn_fit_data_init(&b);
        CHECK(tu_synth(&a, &m, th, NULL, 3, 800, 300, &e) == 0);
        for (size_t g = 0; g < a.ngroups; g++) {
            int gid;
            CHECK(gn_fit_data_group(&b, 180 - a.groups[g].theta_i, a.groups[g].phi_i,
                                    a.groups[g].hemisphere, &gid, &e) == 0);
        }
        for (size_t k = 0; k < a.n; k++) {
            double t, ph;
            gn_dir_to_pab(a.s[k].o, &t, &ph);
            CHECK(gn_fit_data_add(&b, a.s[k].group, 180 - t, ph, a.s[k].y, GN_FIT_BSDF, &e) == 0);
        }
        CHECK(gn_fit_data_weights(&b, 8, &e) == 0);
        gn_interp_opts o;
        gn_interp_opts_default(&o);
        o.nthreads = 2;
        o.grazing_cull_deg = 5;
        gn_interp *ia = NULL, *ib = NULL;
        gn_interp_stats sa, sb;
        CHECK(gn_interp_build(&a, &o, &ia, &sa, &e) == 0);
        CHECK(gn_interp_build(&b, &o, &ib, &sb, &e) == 0);
        if (ia && ib) {
            CHECK(gn_interp_parts(ia) == ((1u << GN_PART_RF) | (1u << GN_PART_TF)));
            CHECK(gn_interp_parts(ib) == ((1u << GN_PART_RB) | (1u << GN_PART_TB)));
            int culled = 0;
            for (int k = 0; k < sb.nnotes; k++)
                culled |= strstr(sb.notes[k], "culled") != NULL;
            CHECK(culled);
            uint64_t s = 3;
            double worst = 0;
            for (int k = 0; k < 300; k++) {
                double i[3], ov[3];
                gn_dir_from_pab(70 * tu_u01(&s), 360 * tu_u01(&s), i);
                gn_dir_from_pab(89 * tu_u01(&s) + (k & 1) * 91, 360 * tu_u01(&s), ov);
                double fa = gn_interp_eval(ia, i, ov);
                i[2] = -i[2], ov[2] = -ov[2];
                double fb = gn_interp_eval(ib, i, ov);
                worst = fmax(worst, fabs(fa - fb) / (fabs(fa) + 1e-6));
            }
            CHECK_MSG(worst < 1e-6, "front vs mirrored back: %g", worst);
            double i[3], ov[3];
            gn_dir_from_pab(30, 0, i);
            gn_dir_from_pab(30, 180, ov);
            CHECK(gn_interp_eval(ib, i, ov) == 0); /* nothing measured from the front */
        }
        gn_interp_free(ia);
        gn_interp_free(ib);
        gn_fit_data_free(&a);
        gn_fit_data_free(&b);
    }
    /* forcing a symmetry overrides the detection */
    {
        const char *names[] = {"auto",      "isotropic", "quadrilateral",
                               "bilateral", "up",        "anisotropic"};
        for (int k = 0; k < 6; k++) {
            gn_isym s;
            CHECK(gn_symmetry_from_name(names[k], &s, NULL) == 0);
            CHECK(s == (gn_isym)(k - 1));
            CHECK(strcmp(gn_symmetry_name(s), names[k]) == 0);
        }
        gn_isym s;
        gn_err e;
        gn_err_clear(&e);
        CHECK(gn_symmetry_from_name("sideways", &s, &e) == GN_EINVAL && strstr(e.msg, "sideways"));
    }
    return check_done("test_interp_mesh");
}
