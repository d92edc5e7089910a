/* export_radiance_tree.c — the tensor tree of a Walter fit for the RADIANCE export: the
 * fit's specular parts only (its Lambert parts kd, kdt are the BSDF material's diffuse
 * arguments, exact), tabulated with bsdf/'s adaptive builder (gn_ttree_build on
 * gn_walter_src) to the export's error budget, reflection on both sides and, when the fit
 * transmits, both transmission directions (a TT3 file has no reciprocity for sampling),
 * written as an LBNL/RADIANCE XML file. Isotropic fits give TT3 (rotation-invariant, so the
 * pab-opto frame is RADIANCE's); anisotropic ones TT4 in RADIANCE's frame (Rz(90°)·v_pab,
 * DESIGN.md §3). */
#include "internal.h"

#include <stdint.h>
#include <string.h>

/* The fit's model as a source for the builder: in RADIANCE's XML frame (rot: v_pab =
 * Rz(−90°)·v_rad, anisotropic fits only) and in RADIANCE's argument order (swap: the
 * reader queries a tree with its "in" = the viewer and "out" = the light, bsdf/bxml_eval.c,
 * so the builder's src(a, b) must be f(light = b, view = a); it matters for the
 * non-reciprocal refracting BTDF). div: n² of the back side, by which the source is divided
 * where its "in" (the view) is at the back, see the builder loop. */
typedef struct fit_src {
    const gn_walter *m;
    int rot, swap;
    double div;
} fit_src;

static void to_pab(const double v[3], double out[3])
{
    out[0] = v[1];
    out[1] = -v[0];
    out[2] = v[2];
}

static double fit_eval(void *ctx, const double a[3], const double b[3])
{
    const fit_src *s = ctx;
    double i[3], o[3];
    const double *x = s->swap ? b : a, *y = s->swap ? a : b;
    if (s->rot) {
        to_pab(x, i);
        to_pab(y, o);
    } else {
        memcpy(i, x, sizeof i);
        memcpy(o, y, sizeof o);
    }
    return gn_walter_value(s->m, i, o) / (a[2] < 0 ? s->div : 1.0);
}

/* The user's progress over all components: component k of n at frac → (k + frac)/n. */
typedef struct prog {
    const gn_export_opts *o;
    int k, n;
} prog;

static void on_progress(void *ctx, double frac)
{
    const prog *pg = ctx;
    pg->o->progress(pg->o->progress_ctx, (pg->k + frac) / pg->n);
}

static double urand(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) * 0x1.0p-53;
}

static void rand_dir(uint64_t *s, int up, double v[3])
{
    double z = urand(s), ph = 2 * M_PI * urand(s), r = sqrt(fmax(0, 1 - z * z));
    v[0] = r * cos(ph);
    v[1] = r * sin(ph);
    v[2] = up ? z : -z;
}

/* Relative RMS √(Σ(x − f)²/Σf²) of the written file x against the specular model in the
 * user's argument order (i towards the light), on random direction pairs of part p
 * (cosine-free uniform directions: a check of the whole component, peaks included only as
 * often as they are hit). */
static double check_part(const gn_bxml *x, const gn_walter *m, int rot, gn_part p)
{
    uint64_t s = 0x5eed0000u + (uint64_t)p;
    double num = 0, den = 0;
    int ifront = p == GN_PART_RF || p == GN_PART_TF;
    int ofront = p == GN_PART_RF || p == GN_PART_TB;
    for (int k = 0; k < 20000; k++) {
        double i[3], o[3], ip[3], op[3];
        rand_dir(&s, ifront, i);
        rand_dir(&s, ofront, o);
        if (rot) {
            to_pab(i, ip);
            to_pab(o, op);
        } else {
            memcpy(ip, i, sizeof ip);
            memcpy(op, o, sizeof op);
        }
        double f = gn_walter_value(m, ip, op), t = gn_bxml_eval(x, i, o);
        num += (t - f) * (t - f);
        den += f * f;
    }
    return den > 0 ? sqrt(num / den) : 0;
}

int gn_export_radiance_tree(const gn_fit_result *r, const char *path, const gn_export_opts *o,
                            gn_text *nt, gn_err *e)
{
    gn_walter spec = r->model;
    spec.c[GN_COL_KD] = 0; /* the material's diffuse arguments */
    spec.c[GN_COL_KDT] = 0;
    int iso = spec.nl.alpha_rx == spec.nl.alpha_ry;
    double budget = o->tree_budget > 0 ? o->tree_budget : 0.05;
    gn_bxml x;
    gn_bxml_init(&x, iso ? GN_BXML_TT3 : GN_BXML_TT4);
    snprintf(x.name, sizeof x.name, "Walter fit (%s), specular parts",
             gn_fit_variant_name(r->variant));
    snprintf(x.manufacturer, sizeof x.manufacturer, "gonio");
    snprintf(x.device_type, sizeof x.device_type, "Other");
    int ntrans = spec.c[GN_COL_T] > 0;
    int rc = 0;
    size_t bytes[4] = {0};
    double secs[4] = {0};
    int done = 0;
    static const int order[4] = {GN_PART_RF, GN_PART_RB, GN_PART_TF, GN_PART_TB};
    for (int k = 0; k < 4 && !rc; k++) {
        int p = order[k], trans = p == GN_PART_TF || p == GN_PART_TB;
        if (trans && !ntrans)
            continue;
        gn_ttree_opts to;
        gn_ttree_opts_default(&to);
        to.rank = iso ? 3 : 4;
        to.error_budget = budget;
        to.max_bytes = o->tree_max_bytes;
        to.max_lg = o->tree_max_lg;
        to.nthreads = o->nthreads;
        prog pg = {o, done, ntrans ? 4 : 2};
        to.progress = o->progress ? on_progress : NULL;
        to.progress_ctx = &pg;
        /* The builder chooses the tolerance on the worse argument order, which a refracting
         * BTDF cannot meet: f(i,o)/n_o² = f(o,i)/n_i². So it tabulates the reciprocal
         * h(view, light) = f(light, view)/n_view² (n = 1 in front, η behind the physical
         * and cal lobes, 1 for the thin sheet), and the values are scaled back by n_view²,
         * a constant of the component (the view is the tree's "in": back for tb). check_part
         * below measures the result in the user's order. */
        double nb2 = spec.nl.tlobe != GN_TLOBE_THIN ? spec.nl.eta * spec.nl.eta : 1;
        double nv2 = p == GN_PART_TB ? nb2 : 1;
        fit_src fs = {&spec, !iso, trans, nb2};
        gn_bsdf_src src;
        if (iso && !trans) {
            gn_walter_src(&spec, &src); /* reciprocal, rotation-invariant: the fast slices */
        } else {
            memset(&src, 0, sizeof src);
            src.ctx = &fs;
            src.eval = fit_eval;
        }
        gn_ttree_stats st;
        memset(&st, 0, sizeof st);
        rc = gn_ttree_build(&x.tt[p], (gn_part)p, &src, &to, &st, e);
        done++;
        if (!rc) {
            x.has[p] = 1;
            bytes[p] = st.text_bytes;
            secs[p] = st.seconds;
            for (size_t v = 0; v < x.tt[p].nval && nv2 != 1; v++)
                x.tt[p].val[v] = (float)(x.tt[p].val[v] * nv2);
        }
    }
    if (!rc)
        rc = gn_bxml_write(&x, path, NULL, e);
    if (!rc) {
        gn_bxml_prepare(&x);
        double worst = 0;
        for (int p = 0; p < 4; p++)
            if (x.has[p]) {
                double err = check_part(&x, &spec, !iso, (gn_part)p);
                worst = fmax(worst, err);
                gn_text_add(nt,
                            "- tensor tree %s (%s, %zu bytes, %.1f s): relative RMS %.3g "
                            "against the fit's specular part on random direction pairs (budget "
                            "%.3g)\n",
                            gn_part_name((gn_part)p), iso ? "TT3" : "TT4", bytes[p], secs[p], err,
                            budget);
            }
        (void)worst;
        gn_text_add(nt, "- the tree holds cell means: narrow peaks keep their energy, their "
                        "shape only to the finest cells\n");
    }
    gn_bxml_free(&x);
    if (rc)
        return rc;
    if (!ntrans)
        gn_text_add(nt, "- no specular transmission in the fit: the tree has reflection only\n");
    return 0;
}
