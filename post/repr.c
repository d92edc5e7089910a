/* repr.c — any stored representation of a BSDF behind one handle: a Walter fit (JSON of
 * `gonio fit walter`), a WKB14 interpolant (`gonio interp`'s binary file) or an LBNL/RADIANCE
 * XML file (tensor tree or Klems). The kind is told from the file's content (XML also by
 * the extension .xml, so that junk before '<?xml' gets the XML reader's own message). The
 * handle evaluates in the pab-opto frame and lends itself as a gn_bsdf_src in a frame rotated
 * about z (90° for RADIANCE's XML frame with upphi 0), so the tree and Klems builders,
 * the error figures and `gonio eval` treat every representation alike. */
#include "post.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define DEG (M_PI / 180.0)

/* First non-blank byte of a file, or -1. */
static int first_byte(const char *path, gn_err *e)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return gn_err_set(e, GN_EIO, "%s: cannot open: %s", path, strerror(errno)), -2;
    int c;
    while ((c = fgetc(f)) != EOF && (c == ' ' || c == '\t' || c == '\r' || c == '\n'))
        ;
    fclose(f);
    return c == EOF ? -1 : c;
}

int gn_repr_open(const char *path, gn_repr *r, gn_err *e)
{
    memset(r, 0, sizeof *r);
    snprintf(r->path, sizeof r->path, "%s", path);
    int c = first_byte(path, e);
    if (c == -2)
        return e->code;
    if (c == '{') {
        gn_walter_params p;
        int rc = gn_fit_json_load(path, &r->m, &p, e);
        if (rc)
            return rc;
        r->kind = GN_REPR_FIT;
        r->parts = 1u << GN_PART_RF;
        if (r->m.c[GN_COL_T] > 0 || r->m.c[GN_COL_KDT] > 0)
            r->parts |= 1u << GN_PART_TF;
        r->isotropic = r->m.nl.alpha_rx == r->m.nl.alpha_ry;
        return 0;
    }
    size_t pl = strlen(path);
    if (c == '<' || (pl >= 4 && strcasecmp(path + pl - 4, ".xml") == 0)) {
        r->x = malloc(sizeof *r->x);
        if (!r->x)
            return gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
        gn_bxml_init(r->x, GN_BXML_TT3);
        int rc = gn_bxml_read(path, r->x, e);
        if (rc) {
            gn_bxml_free(r->x);
            free(r->x);
            r->x = NULL;
            return rc;
        }
        r->kind = GN_REPR_XML;
        for (int p = 0; p < 4; p++)
            if (r->x->has[p])
                r->parts |= 1u << p;
        r->isotropic = r->x->kind == GN_BXML_TT3;
        return 0;
    }
    int rc = gn_interp_load(path, &r->ip, e);
    if (rc) {
        if (c != -1 && !(c >= 0 && c < 32) && c < 127 && e->code == GN_EFORMAT)
            return gn_err_set(e, GN_EFORMAT,
                              "%s: not a fit (JSON), an interpolant or a BSDF XML file", path);
        return rc;
    }
    r->kind = GN_REPR_INTERP;
    r->parts = gn_interp_parts(r->ip);
    r->isotropic = gn_interp_symmetry(r->ip) == GN_SYM_ISO;
    return 0;
}

void gn_repr_close(gn_repr *r)
{
    if (r->ip)
        gn_interp_free(r->ip);
    if (r->x) {
        gn_bxml_free(r->x);
        free(r->x);
    }
    memset(r, 0, sizeof *r);
}

const char *gn_repr_kind_name(gn_repr_kind k)
{
    switch (k) {
    case GN_REPR_FIT: return "walter fit";
    case GN_REPR_INTERP: return "interpolant";
    case GN_REPR_XML: return "xml";
    }
    return "?";
}

/* v rotated about z by a (radians) into out (may alias). */
static void rotz(const double v[3], double a, double out[3])
{
    double c = cos(a), s = sin(a);
    double x = c * v[0] - s * v[1], y = s * v[0] + c * v[1];
    out[0] = x;
    out[1] = y;
    out[2] = v[2];
}

double gn_repr_eval(const gn_repr *r, const double i[3], const double o[3])
{
    switch (r->kind) {
    case GN_REPR_FIT:
        return gn_walter_value(&r->m, i, o);
    case GN_REPR_INTERP:
        return gn_interp_eval(r->ip, i, o);
    case GN_REPR_XML: {
        /* The file's frame is RADIANCE's: pab-opto φ + 90° (upphi 0). */
        double a[3], b[3];
        rotz(i, 90 * DEG, a);
        rotz(o, 90 * DEG, b);
        return gn_bxml_eval(r->x, a, b);
    }
    }
    return 0;
}

/* The rotated view: src vectors are Rz(rot)·v_pab. */
static double view_eval(void *ctx, const double i[3], const double o[3])
{
    const gn_repr *r = ctx;
    double a[3], b[3];
    if (r->kind == GN_REPR_XML) {
        rotz(i, (90 - r->rot_deg) * DEG, a);
        rotz(o, (90 - r->rot_deg) * DEG, b);
        return gn_bxml_eval(r->x, a, b);
    }
    rotz(i, -r->rot_deg * DEG, a);
    rotz(o, -r->rot_deg * DEG, b);
    return gn_repr_eval(r, a, b);
}

void gn_repr_src(gn_repr *r, double rot_deg, gn_bsdf_src *src)
{
    memset(src, 0, sizeof *src);
    if (r->kind == GN_REPR_INTERP) {
        gn_interp_src(r->ip, rot_deg, src);
        return;
    }
    r->rot_deg = rot_deg;
    src->ctx = r;
    src->eval = view_eval;
}
