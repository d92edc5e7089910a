/* export_radiance_tree.c — the tensor tree of a Walter fit for the RADIANCE export: the
 * fit's specular parts only (its Lambert parts kd, kdt are the BSDF material's diffuse
 * arguments, exact), tabulated with bsdf/'s adaptive builder (gn_ttree_build on
 * gn_walter_src) to the export's error budget, reflection on both sides and, when the fit
 * transmits, both transmission directions (a TT3 file has no reciprocity for sampling),
 * written as an LBNL/RADIANCE XML file. Isotropic fits give TT3 (rotation-invariant, so the
 * pab-opto frame is RADIANCE's); anisotropic ones TT4 in RADIANCE's frame (Rz(90°)·v_pab,
 * DESIGN.md §3). */
#include "internal.h"

#include <string.h>

/* The fit's model seen in RADIANCE's XML frame: v_pab = Rz(−90°)·v_rad. */
typedef struct rot_src {
    const gn_walter *m;
} rot_src;

static void to_pab(const double v[3], double out[3])
{
    out[0] = v[1];
    out[1] = -v[0];
    out[2] = v[2];
}

static double rot_eval(void *ctx, const double i[3], const double o[3])
{
    const rot_src *s = ctx;
    double a[3], b[3];
    to_pab(i, a);
    to_pab(o, b);
    return gn_walter_value(s->m, a, b);
}

int gn_export_radiance_tree(const gn_fit_result *r, const char *path, const gn_export_opts *o,
                            gn_text *nt, gn_err *e)
{
    gn_walter spec = r->model;
    spec.c[GN_COL_KD] = 0; /* the material's diffuse arguments */
    spec.c[GN_COL_KDT] = 0;
    int iso = spec.nl.alpha_rx == spec.nl.alpha_ry;
    gn_bsdf_src src;
    rot_src rs = {&spec};
    if (iso) {
        gn_walter_src(&spec, &src);
    } else {
        memset(&src, 0, sizeof src);
        src.ctx = &rs;
        src.eval = rot_eval;
    }
    gn_bxml x;
    gn_bxml_init(&x, iso ? GN_BXML_TT3 : GN_BXML_TT4);
    snprintf(x.name, sizeof x.name, "Walter fit (%s), specular parts",
             gn_fit_variant_name(r->variant));
    snprintf(x.manufacturer, sizeof x.manufacturer, "gonio");
    snprintf(x.device_type, sizeof x.device_type, "Other");
    int ntrans = spec.c[GN_COL_T] > 0;
    int rc = 0;
    double worst = 0;
    for (int p = 0; p < 4 && !rc; p++) {
        if ((p == GN_PART_TF || p == GN_PART_TB) && !ntrans)
            continue;
        gn_ttree_opts to;
        gn_ttree_opts_default(&to);
        to.rank = iso ? 3 : 4;
        to.tolerance = -1;
        to.error_budget = o->tree_budget > 0 ? o->tree_budget : 0.05;
        to.max_bytes = o->tree_max_bytes;
        to.nthreads = o->nthreads;
        to.progress = o->progress;
        to.progress_ctx = o->progress_ctx;
        gn_ttree_stats st;
        memset(&st, 0, sizeof st);
        rc = gn_ttree_build(&x.tt[p], (gn_part)p, &src, &to, &st, e);
        if (!rc) {
            x.has[p] = 1;
            if (isfinite(st.est_rel_rms))
                worst = fmax(worst, st.est_rel_rms);
        }
    }
    if (!rc)
        rc = gn_bxml_write(&x, path, NULL, e);
    gn_bxml_free(&x);
    if (rc)
        return rc;
    gn_text_add(nt, "- tensor tree (%s): estimated relative RMS %.3g against the fit's specular "
                "parts (budget %.3g); cell means, not point values, near narrow peaks\n",
                iso ? "TT3" : "TT4", worst, o->tree_budget > 0 ? o->tree_budget : 0.05);
    if (!ntrans)
        gn_text_add(nt, "- no specular transmission in the fit: the tree has reflection only\n");
    return 0;
}
