/* data_pab.c — samples in from pab-opto Mountain files: one file is one group (incident
 * direction × hemisphere); BSDF, BRDF and BTDF values are taken as they are, DSF is
 * divided by |cos θo|, raw detector files are refused (normalise them first). */
#include "internal.h"
#include "pabopto.h"

int gn_fit_data_load_pab(gn_fit_data *d, const char *path, gn_err *e)
{
    gn_pab_reader *r = NULL;
    int rc = gn_pab_open(&r, path, e);
    if (rc)
        return rc;
    const gn_pab_header *h = gn_pab_header_get(r);
    if (h->quantity == GN_PAB_RAW) {
        gn_pab_close(r);
        return gn_err_set(e, GN_EFORMAT, "%s: raw detector values (%s): normalise first",
                          path, h->unit ? h->unit : "raw");
    }
    gn_fit_quantity q = h->quantity == GN_PAB_DSF ? GN_FIT_DSF : GN_FIT_BSDF;
    gn_pab_sample s;
    int gid = -1;
    while ((rc = gn_pab_next(r, &s, e)) == 1) {
        if (gid < 0 &&
            (rc = gn_fit_data_group(d, h->theta_i, h->phi_i, gn_pab_hemisphere(r), &gid, e)))
            break;
        if ((rc = gn_fit_data_add(d, gid, s.theta, s.phi, s.v[0], q, e)))
            break;
    }
    if (rc == 0 && gid < 0)
        rc = gn_err_set(e, GN_EFORMAT, "%s: no data lines", path);
    gn_pab_close(r);
    return rc < 0 ? rc : 0;
}
