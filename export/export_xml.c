/* export_xml.c — RADIANCE export of a tabulated representation: a tensor-tree (TT3/TT4) or
 * Klems LBNL/RADIANCE XML file. The file is read with bsdf/'s reader first (so a broken
 * file fails here, not in rtrace), copied byte for byte to <base>.radiance.xml beside
 * <base>.rad, and referenced by the BSDF material, whose diffuse arguments are 0: the
 * file holds every component it has (RADIANCE splits the Lambertian part off at load). */
#include "internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* Copy src to dst (same file: nothing to do). */
static int copy_file(const char *src, const char *dst, gn_err *e)
{
    struct stat a, b;
    if (stat(src, &a) == 0 && stat(dst, &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino)
        return 0;
    FILE *in = fopen(src, "rb");
    if (!in)
        return gn_err_set(e, GN_EIO, "%s: cannot open: %s", src, strerror(errno));
    FILE *out = fopen(dst, "wb");
    if (!out) {
        fclose(in);
        return gn_err_set(e, GN_EIO, "%s: cannot create: %s", dst, strerror(errno));
    }
    char buf[65536];
    size_t n;
    int bad = 0;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, n, out) != n) {
            bad = 1;
            break;
        }
    bad |= ferror(in);
    fclose(in);
    bad |= fclose(out) != 0;
    return bad ? gn_err_set(e, GN_EIO, "%s: copy from %s failed", dst, src) : 0;
}

int gn_export_radiance_xml(const char *xml_path, const char *dir, const char *base,
                           gn_export_files *files, gn_text *nt, gn_err *e)
{
    gn_bxml x;
    gn_bxml_init(&x, GN_BXML_TT3);
    int rc = gn_bxml_read(xml_path, &x, e);
    if (rc) {
        gn_bxml_free(&x);
        return rc;
    }
    gn_bxml_kind kind = x.kind;
    int has[4];
    memcpy(has, x.has, sizeof has);
    gn_bxml_free(&x);
    char xml[4096], rad[4096];
    if ((rc = gn_export_name(dir, base, ".radiance.xml", xml, sizeof xml, files, e)) ||
        (rc = copy_file(xml_path, xml, e)) ||
        (rc = gn_export_name(dir, base, ".rad", rad, sizeof rad, files, e)))
        return rc;
    FILE *f = fopen(rad, "w");
    if (!f)
        return gn_err_set(e, GN_EIO, "%s: cannot create", rad);
    const char *kn = kind == GN_BXML_KLEMS ? "Klems"
                     : kind == GN_BXML_TT3 ? "TensorTree3"
                                           : "TensorTree4";
    fprintf(f,
            "# %s.rad - RADIANCE BSDF material from gonio: the %s file %s.radiance.xml\n"
            "# (looked up on RAYPATH, which starts with the current directory); every\n"
            "# component is in the file, so the material has no diffuse arguments.\n"
            "# Up vector 0 0 1 (world +Z is the file's +Y): change it for a horizontal surface.\n",
            base, kn, base);
    char xname[300];
    snprintf(xname, sizeof xname, "%s.radiance.xml", base);
    gn_export_rad_material(f, base, xname, 0, NULL);
    if (fclose(f) != 0)
        return gn_err_set(e, GN_EIO, "%s: write failed", rad);
    static const char *const pn[4] = {"front reflection", "back reflection",
                                      "front-incident transmission", "back-incident transmission"};
    for (int p = 0; p < 4; p++)
        if (!has[p])
            gn_text_add(nt, "- %s: not in the file (RADIANCE %s)\n", pn[p],
                        p < 2 ? "reflects nothing there" : "uses the other transmission");
    gn_text_add(nt, "- colour: RADIANCE gets the file's own channels (gonio writes CIE-Y only: "
                    "grey)\n");
    if (kind == GN_BXML_KLEMS)
        gn_text_add(
            nt, "- Klems patches (~5-15 deg): peaks narrower than a patch are spread over it\n");
    return 0;
}
