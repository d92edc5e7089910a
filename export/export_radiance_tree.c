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

/* The user's progress over all components: component k of n, build attempt a at frac →
 * (k + 1 − 2^−a (1 − frac/2))/n, rising through the rebuilds. */
typedef struct prog {
    const gn_export_opts *o;
    int k, n, a;
} prog;

static void on_progress(void *ctx, double frac)
{
    const prog *pg = ctx;
    double v = 1.0 - ldexp(1.0 - 0.5 * frac, -pg->a);
    pg->o->progress(pg->o->progress_ctx, (pg->k + v) / pg->n);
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
/* The pairs of check_part: the rel RMS is peak-dominated, so a few peak pairs decide it
 * and 20 000 pairs read a 12 kB tree 24 % low against 200 000 (test_export_parts). */
#define CHECK_PAIRS 100000
static double check_part(const gn_bxml *x, const gn_walter *m, int rot, gn_part p)
{
    uint64_t s = 0x5eed0000u + (uint64_t)p;
    double num = 0, den = 0;
    int ifront = p == GN_PART_RF || p == GN_PART_TF;
    int ofront = p == GN_PART_RF || p == GN_PART_TB;
    for (int k = 0; k < CHECK_PAIRS; k++) {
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

#define TREE_ATTEMPTS 3 /* builds per component at most: the first and two rebuilds */

/* One component p of the tree: built with the builder's choice (tolerance < 0) for
 * builder budget b, capped at o->tree_max_bytes, its error then measured with check_part
 * (the export's own measure: uniform random pairs in the user's argument order, which
 * weighs the grazing peaks the builder's per-incidence estimate plays down). While that
 * misses the budget and the size stays under the cap, rebuilt with the builder's budget
 * scaled by 0.8·budget/error and, when the tree reached its depth limit, one level
 * deeper (TT3 up to 12, TT4 up to 8) — and when that deeper tree came out worse, at the
 * best tree's depth with its budget so scaled; when the cap bound it, rebuilt once with
 * twice the builder's budget (the builder's cut to the cap follows its own estimate, and an
 * uncut smaller tree can be closer by this measure). p is the block built, u the user's
 * component it serves (check_part's pairs; see user_part). The best tree (least error)
 * stays in x->tt[p]; *err, *bytes, *secs (summed), *capped (the cap bound it) and
 * *attempts describe it. */
static int build_part(gn_bxml *x, gn_part p, gn_part u, gn_walter *spec, int iso, double budget,
                      const gn_export_opts *o, prog *pg, double *err, size_t *bytes, double *secs,
                      int *capped, int *attempts, gn_err *e)
{
    int trans = p == GN_PART_TF || p == GN_PART_TB;
    /* The builder chooses the tolerance on the worse argument order, which a refracting
     * BTDF cannot meet: f(i,o)/n_o² = f(o,i)/n_i². So it tabulates the reciprocal
     * h(view, light) = f(light, view)/n_view² (n = 1 in front, η behind the physical and
     * cal lobes, 1 for the thin sheet), and the values are scaled back by n_view², a
     * constant of the component (the view is the tree's "in": back for tb). check_part
     * measures the result in the user's order. */
    double nb2 = spec->nl.tlobe != GN_TLOBE_THIN ? spec->nl.eta * spec->nl.eta : 1;
    double nv2 = p == GN_PART_TB ? nb2 : 1;
    fit_src fs = {spec, !iso, trans, nb2};
    gn_bsdf_src src;
    if (iso && !trans) {
        gn_walter_src(spec, &src); /* reciprocal, rotation-invariant: the fast slices */
    } else {
        memset(&src, 0, sizeof src);
        src.ctx = &fs;
        src.eval = fit_eval;
    }
    int lg_cap = iso ? 12 : 8, lg = o->tree_max_lg;
    double b = budget;
    gn_ttree best;
    gn_ttree_init(&best, iso ? 3 : 4);
    double best_err = INFINITY, best_b = b;
    int loosened = 0, deepened = 0, best_lg = lg, stay = 0;
    *secs = 0;
    *attempts = 0;
    int rc = 0;
    for (int a = 0; a < TREE_ATTEMPTS && !rc; a++) {
        gn_ttree_opts to;
        gn_ttree_opts_default(&to);
        to.rank = iso ? 3 : 4;
        to.error_budget = b;
        to.max_bytes = o->tree_max_bytes;
        to.max_lg = lg;
        to.nthreads = o->nthreads;
        pg->a = a;
        to.progress = o->progress ? on_progress : NULL;
        to.progress_ctx = pg;
        gn_ttree_stats st;
        memset(&st, 0, sizeof st);
        rc = gn_ttree_build(&x->tt[p], p, &src, &to, &st, e);
        if (rc)
            break;
        (*attempts)++;
        *secs += st.seconds;
        for (size_t v = 0; v < x->tt[p].nval && nv2 != 1; v++)
            x->tt[p].val[v] = (float)(x->tt[p].val[v] * nv2);
        x->has[p] = 1;
        gn_bxml_prepare(x);
        double ep = check_part(x, spec, !iso, u);
        int at_cap = o->tree_max_bytes && st.text_bytes >= 0.8 * (double)o->tree_max_bytes;
        int improved = ep < best_err;
        if (improved) {
            gn_ttree tmp = best;
            best = x->tt[p];
            x->tt[p] = tmp;
            best_err = ep;
            best_b = b;
            best_lg = lg;
            *bytes = st.text_bytes;
            *capped = at_cap;
        }
        if (ep <= budget)
            break;
        if (deepened && !improved) {
            /* the deeper tree spread its bytes over more levels and came out worse (the
             * demo's t_front: 0.106 at depth 10, 545 kB; at depth 11 0.114 at the 1 MB cap):
             * back to the best tree's depth with the tighter budget (there 0.084, 999 kB) */
            lg = best_lg;
            b = fmax(1e-3, best_b * 0.8 * budget / best_err);
            deepened = 0;
            stay = 1;
            continue;
        }
        deepened = 0;
        if (at_cap) {
            /* the builder fitted its choice into the cap by its own estimate, which need
             * not be the best tree of that size by this measure: once, a looser builder
             * budget (a tree it did not have to cut) */
            if (loosened)
                break;
            loosened = 1;
            b = fmin(1.0, 2 * b);
            continue;
        }
        int deepest = lg > 0 ? lg : (iso ? 10 : 6);
        if (!stay && st.max_lg >= deepest && deepest < lg_cap) {
            lg = deepest + 1;
            deepened = 1;
        }
        b = fmax(1e-3, b * 0.8 * budget / ep);
    }
    gn_ttree_free(&x->tt[p]);
    x->tt[p] = best;
    if (rc) {
        x->has[p] = 0;
        return rc;
    }
    gn_bxml_prepare(x);
    *err = best_err;
    return 0;
}

/* The user's component (light side, view side; the scene's r_front … t_back) that block p
 * serves: the reader picks a transmission block by the view's side (gn_bxml_eval: its
 * "in" is the view), so light in front with the view behind (t_front) is read from block
 * tb and t_back from tf. A file with one transmission block would otherwise be read
 * through RADIANCE's fallback to the other side, which assumes reciprocity: off by η² for
 * a refracting lobe. */
static gn_part user_part(gn_part p)
{
    return p == GN_PART_TF ? GN_PART_TB : p == GN_PART_TB ? GN_PART_TF : p;
}

static const char *user_name(gn_part u)
{
    static const char *const n[4] = {"r_front", "r_back", "t_front", "t_back"};
    return n[u];
}

int gn_export_radiance_tree(const gn_fit_result *r, const char *path, const gn_export_opts *o,
                            gn_export_tree_info *ti, gn_text *nt, gn_err *e)
{
    gn_walter spec = r->model;
    spec.c[GN_COL_KD] = 0; /* the material's diffuse arguments */
    spec.c[GN_COL_KDT] = 0;
    unsigned parts = gn_x_parts(o->parts);
    int iso = spec.nl.alpha_rx == spec.nl.alpha_ry;
    double budget = o->tree_budget > 0 ? o->tree_budget : 0.05;
    gn_bxml x;
    gn_bxml_init(&x, iso ? GN_BXML_TT3 : GN_BXML_TT4);
    snprintf(x.name, sizeof x.name, "Walter fit (%s), specular parts",
             gn_fit_variant_name(r->variant));
    snprintf(x.manufacturer, sizeof x.manufacturer, "gonio");
    snprintf(x.device_type, sizeof x.device_type, "Other");
    int ntrans = spec.c[GN_COL_T] > 0;
    int rc = 0, n = 0;
    static const gn_part order[4] = {GN_PART_RF, GN_PART_RB, GN_PART_TF, GN_PART_TB};
    for (int k = 0; k < 4; k++)
        n += (parts & (1u << user_part(order[k]))) && (ntrans || order[k] < GN_PART_TF);
    size_t bytes[4] = {0};
    double secs[4] = {0}, err[4] = {0};
    int capped[4] = {0}, tries[4] = {0}, done = 0;
    memset(ti, 0, sizeof *ti);
    ti->budget = budget;
    ti->cap = o->tree_max_bytes;
    for (int k = 0; k < 4 && !rc; k++) {
        gn_part p = order[k];
        int trans = p == GN_PART_TF || p == GN_PART_TB;
        if (!(parts & (1u << user_part(p))) || (trans && !ntrans))
            continue;
        prog pg = {o, done, n, 0};
        rc = build_part(&x, p, user_part(p), &spec, iso, budget, o, &pg, &err[p], &bytes[p],
                        &secs[p], &capped[p], &tries[p], e);
        done++;
        if (!rc && o->progress)
            o->progress(o->progress_ctx, (double)done / n);
    }
    if (!rc && n == 0)
        rc = gn_err_set(e, GN_EINVAL,
                        "export radiance: no specular component to tabulate (the fit has no "
                        "specular transmission and the export wants transmission only)");
    if (!rc)
        rc = gn_bxml_write(&x, path, NULL, e);
    if (!rc) {
        int worst = -1, anycap = 0;
        ti->built = 1;
        ti->met = 1;
        for (int p = 0; p < 4; p++)
            if (x.has[p]) {
                gn_text_add(nt,
                            "- tensor tree %s (block %s, %s, %zu bytes, %.1f s, %d build%s): "
                            "relative RMS %.3g against the fit's specular part on random "
                            "direction pairs (budget %.3g)\n",
                            user_name(user_part((gn_part)p)), gn_part_name((gn_part)p),
                            iso ? "TT3" : "TT4", bytes[p], secs[p], tries[p],
                            tries[p] == 1 ? "" : "s", err[p], budget);
                if (worst < 0 || err[p] > err[worst])
                    worst = p;
                ti->bytes += bytes[p];
                if (bytes[p] > ti->max_component_bytes)
                    ti->max_component_bytes = bytes[p];
                anycap |= capped[p] && err[p] > budget;
            }
        ti->error = err[worst];
        ti->met = ti->error <= budget;
        if (ti->met)
            snprintf(ti->line, sizeof ti->line,
                     "tensor tree: error %.3g meets budget %.3g at %zu bytes (%d component%s)",
                     ti->error, budget, ti->bytes, n, n == 1 ? "" : "s");
        else if (anycap)
            snprintf(ti->line, sizeof ti->line,
                     "tensor tree: budget %.3g missed by %.3g (error %.3g, %s) at %zu bytes: the "
                     "cap of %zu bytes per component binds (raise max_tree_bytes)",
                     budget, ti->error - budget, ti->error, user_name(user_part((gn_part)worst)),
                     ti->bytes, ti->cap);
        else
            snprintf(ti->line, sizeof ti->line,
                     "tensor tree: budget %.3g missed by %.3g (error %.3g, %s) at %zu bytes: "
                     "the closest of %d builds (deeper trees stopped helping)",
                     budget, ti->error - budget, ti->error, user_name(user_part((gn_part)worst)),
                     ti->bytes, tries[worst]);
        gn_text_add(nt, "- %s\n", ti->line);
        gn_text_add(nt, "- the tree holds cell means: narrow peaks keep their energy, their "
                        "shape only to the finest cells\n");
    }
    gn_bxml_free(&x);
    if (rc)
        return rc;
    if (!ntrans && (parts & GN_X_T))
        gn_text_add(nt, "- no specular transmission in the fit: the tree has reflection only\n");
    return 0;
}
