/* test_export_files.c — what every export target writes (issue 12 §5): the file names of
 * each target, spelled out here by hand, exist and no two targets share one, and nothing
 * else lands in the directory; the RADIANCE .rad (read as text here) references the tensor
 * tree it names, that file parses with bsdf/'s reader, and its values plus the .rad's
 * diffuse arguments match the Walter model — evaluated from the paper's parameters with
 * gn_walter_eval, not through the export — within the tree's accuracy at a few
 * directions away from the peaks and in directional reflectance/transmittance from both
 * sides; an XML representation (that tree, and a Klems file built here) exports to
 * RADIANCE (a byte copy and a .rad with no diffuse arguments) and to nothing else, with
 * the reason in the notes; a broken XML file is refused and writes nothing. */
#include "check.h"
#include "export/export_util.h"
#include "export.h"
#include "fit.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define KD 0.05
#define KDT 0.03

static int count_files(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *de;
    while (d && (de = readdir(d)))
        n += de->d_name[0] != '.';
    if (d)
        closedir(d);
    return n;
}

static char *slurp(const char *path, long *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    fclose(f);
    if (s)
        s[n] = 0;
    if (len)
        *len = n;
    return s;
}

/* The .rad after its comment lines: "void BSDF <name>", the 6 string arguments, "0",
 * then the count of real arguments and the values. Returns the count (-1: malformed). */
static int parse_rad(const char *text, char *name, char *xml, double up[3], double *vals)
{
    const char *p = text;
    while (*p == '#') {
        p = strchr(p, '\n');
        if (!p)
            return -1;
        p++;
    }
    char mod[64], type[64], thick[64], func[64];
    int ns, n0, nr, used = 0;
    if (sscanf(p, "%63s %63s %255s %d %63s %4095s %lf %lf %lf %63s %d %d%n", mod, type, name, &ns,
               thick, xml, &up[0], &up[1], &up[2], func, &n0, &nr, &used) != 12)
        return -1;
    if (strcmp(mod, "void") || strcmp(type, "BSDF") || ns != 6 || strcmp(thick, "0") ||
        strcmp(func, ".") || n0 != 0 || nr < 0 || nr > 9)
        return -1;
    p += used;
    for (int k = 0; k < nr; k++) {
        int u = 0;
        if (sscanf(p, "%lf%n", &vals[k], &u) != 1)
            return -1;
        p += u;
    }
    while (*p == ' ' || *p == '\n')
        p++;
    return *p ? -1 : nr;
}

int main(void)
{
    gn_err e;
    gn_err_clear(&e);
    char dir[4096], dir2[4096];
    snprintf(dir, sizeof dir, "%s/tests/export-files", GN_BINARY_DIR);
    snprintf(dir2, sizeof dir2, "%s/tests/export-files-xml", GN_BINARY_DIR);
    fresh_dir(dir);
    fresh_dir(dir2);

    /* a rough physical fit: lobes wide enough that a -g 6-class tree resolves them */
    gn_walter_params p;
    memset(&p, 0, sizeof p);
    p.model = GN_MODEL_WALTER;
    p.kd = KD, p.ksr = 0.9, p.f0r = 0.04, p.alpha_r = p.alpha_rx = p.alpha_ry = 0.3;
    p.kst = 0.85, p.alpha_t = 0.35, p.eta_i = 1, p.eta_o = 1.5, p.f0t = 0.04, p.kdt = KDT;
    gn_fit_result r = export_fit_of(&p);

    /* 1. every target's names, by hand */
    static const char *const want[GN_EXPORT_NTARGETS][3] = {
        {"m.cal", "m.radiance.xml", "m.rad"}, {"m.mitsuba.xml"}, {"m.pbrt"}, {"m.gltf"}};
    static const int nwant[GN_EXPORT_NTARGETS] = {3, 1, 1, 1};
    gn_export_files fl[GN_EXPORT_NTARGETS];
    gn_export_repr rep = {GN_EXPORT_FIT, &r, NULL};
    for (int t = 0; t < GN_EXPORT_NTARGETS; t++) {
        char *notes = NULL;
        CHECK_MSG(gn_export_repr_write(&rep, (gn_export_target)t, dir, "m", NULL, &fl[t], &notes,
                                       &e) == 0,
                  "%s: %s", gn_export_target_name((gn_export_target)t), e.msg);
        CHECK_MSG(notes && strlen(notes) > 10, "%s: no notes",
                  gn_export_target_name((gn_export_target)t));
        fprintf(stderr, "%s notes:\n%s", gn_export_target_name((gn_export_target)t),
                notes ? notes : "");
        free(notes);
        CHECK_MSG(fl[t].n == nwant[t], "%s: %d files", gn_export_target_name((gn_export_target)t),
                  fl[t].n);
        for (int k = 0; k < fl[t].n && k < nwant[t]; k++) {
            CHECK_MSG(strcmp(fl[t].name[k], want[t][k]) == 0, "%s: %s, want %s",
                      gn_export_target_name((gn_export_target)t), fl[t].name[k], want[t][k]);
            char path[4400];
            snprintf(path, sizeof path, "%s/%s", dir, want[t][k]);
            struct stat st;
            CHECK_MSG(stat(path, &st) == 0 && st.st_size > 50, "%s missing or empty", path);
        }
    }
    /* no two targets share a name, and nothing else was written */
    int total = 0;
    for (int t = 0; t < GN_EXPORT_NTARGETS; t++)
        for (int k = 0; k < fl[t].n; k++, total++)
            for (int u = t + 1; u < GN_EXPORT_NTARGETS; u++)
                for (int j = 0; j < fl[u].n; j++)
                    CHECK_MSG(strcmp(fl[t].name[k], fl[u].name[j]) != 0, "%s shared by %s and %s",
                              fl[t].name[k], gn_export_target_name((gn_export_target)t),
                              gn_export_target_name((gn_export_target)u));
    CHECK(total == 6);
    CHECK_MSG(count_files(dir) == 6, "%d files in %s", count_files(dir), dir);

    /* 2. the .rad references the tree that exists, with the Lambert parts as arguments */
    char path[8400], name[256], xml[4096];
    snprintf(path, sizeof path, "%s/m.rad", dir);
    char *rad = slurp(path, NULL);
    CHECK(rad != NULL);
    CHECK_MSG(!rad || !strstr(rad, "bsdf2ttree"), "the .rad still prints a recipe");
    double up[3], v[9];
    int nv = rad ? parse_rad(rad, name, xml, up, v) : -1;
    CHECK_MSG(nv == 9, "%s: malformed (%d)\n%s", path, nv, rad ? rad : "");
    free(rad);
    CHECK(nv == 9 && strcmp(name, "m") == 0 && strcmp(xml, "m.radiance.xml") == 0);
    CHECK(up[0] == 0 && up[1] == 0 && up[2] == 1);
    for (int k = 0; k < 9 && nv == 9; k++)
        CHECK_NEAR(v[k], k < 6 ? KD : KDT, 1e-9, 0);
    snprintf(path, sizeof path, "%s/%s", dir, nv == 9 ? xml : "?");
    CHECK_MSG(access(path, R_OK) == 0, "%s: referenced, missing", path);

    /* 3. the tree read back, against the model from the paper's parameters */
    gn_bxml x;
    gn_bxml_init(&x, GN_BXML_KLEMS);
    CHECK_MSG(gn_bxml_read(path, &x, &e) == 0, "%s", e.msg);
    CHECK(x.kind == GN_BXML_TT3);
    CHECK(x.has[GN_PART_RF] && x.has[GN_PART_RB] && x.has[GN_PART_TF] && x.has[GN_PART_TB]);
    /* (θi, φi, θo, φo) pab-opto degrees: reflection and transmission, both sides, away from
     * the lobes' edges (where the model drops to 0 and a cell mean cannot follow). The
     * tolerances are the tree's accuracy on smooth parts: 5 % for the wide reflection lobe,
     * 15 % for the steeper transmission lobes (a wrong argument order is a factor η² = 2.25
     * off, a missing Lambert part > 20 % at most of these directions). */
    static const double dirs[][4] = {{0, 0, 40, 0},     {30, 0, 10, 90},   {45, 90, 20, 0},
                                     {20, 0, 60, 180},  {0, 0, 150, 0},    {30, 0, 130, 90},
                                     {40, 0, 135, 180}, {150, 0, 140, 90}, {160, 0, 20, 0},
                                     {140, 45, 30, 200}};
    double worst = 0;
    for (size_t k = 0; k < sizeof dirs / sizeof dirs[0]; k++) {
        double i[3], o[3], f;
        gn_dir_from_pab(dirs[k][0], dirs[k][1], i);
        gn_dir_from_pab(dirs[k][2], dirs[k][3], o);
        CHECK_MSG(gn_walter_eval(&p, i, o, &f, &e) == 0, "%s", e.msg);
        double lam = (i[2] * o[2] > 0 ? KD : KDT) / M_PI;
        double g = gn_bxml_eval(&x, i, o) + lam;
        double rel = fabs(g - f) / f;
        worst = fmax(worst, rel);
        fprintf(stderr, "tree (%g %g %g %g): model %.5g tree+diffuse %.5g rel %.3f\n", dirs[k][0],
                dirs[k][1], dirs[k][2], dirs[k][3], f, g, rel);
        CHECK_MSG(rel < (i[2] * o[2] > 0 ? 0.05 : 0.15), "(%g %g %g %g): model %.5g, tree %.5g",
                  dirs[k][0], dirs[k][1], dirs[k][2], dirs[k][3], f, g);
    }
    fprintf(stderr, "tree: worst relative difference %.3f at %zu directions\n", worst,
            sizeof dirs / sizeof dirs[0]);
    /* energy kept: directional reflectance and transmittance of tree + diffuse against the
     * model, for light from the front and from the back (midpoint rule in cos θo, φo) */
    for (int side = 0; side < 2; side++)
        for (int refl = 0; refl < 2; refl++) {
            double i[3], ef = 0, et = 0;
            gn_dir_from_pab(side ? 150 : 30, 0, i);
            int n = 200;
            double zs = (refl ? 1 : -1) * (i[2] > 0 ? 1 : -1);
            for (int a = 0; a < n; a++)
                for (int b = 0; b < 2 * n; b++) {
                    double ct = (a + 0.5) / n, ph = 2 * M_PI * (b + 0.5) / (2 * n),
                           st = sqrt(1 - ct * ct);
                    double o[3] = {st * cos(ph), st * sin(ph), zs * ct}, f;
                    double dw = (1.0 / n) * (M_PI / n);
                    gn_walter_eval(&p, i, o, &f, &e);
                    ef += f * ct * dw;
                    et += (gn_bxml_eval(&x, i, o) + (refl ? KD : KDT) / M_PI) * ct * dw;
                }
            fprintf(stderr, "%s energy, light from the %s: model %.5f tree+diffuse %.5f\n",
                    refl ? "reflected" : "transmitted", side ? "back" : "front", ef, et);
            CHECK_MSG(fabs(et - ef) < 0.03 * ef, "%s %s", refl ? "R" : "T",
                      side ? "back" : "front");
        }
    gn_bxml_free(&x);

    /* 4. the tree as an XML representation: RADIANCE only */
    gn_export_repr xr = {GN_EXPORT_XML, NULL, path};
    for (int t = 0; t < GN_EXPORT_NTARGETS; t++)
        CHECK(gn_export_supports(GN_EXPORT_XML, (gn_export_target)t) == (t == GN_EXPORT_RADIANCE));
    for (int t = 0; t < GN_EXPORT_NTARGETS; t++) {
        char *notes = NULL;
        gn_export_files f2;
        CHECK_MSG(
            gn_export_repr_write(&xr, (gn_export_target)t, dir2, "t", NULL, &f2, &notes, &e) == 0,
            "%s", e.msg);
        if (t == GN_EXPORT_RADIANCE) {
            CHECK(f2.n == 2 && strcmp(f2.name[0], "t.radiance.xml") == 0 &&
                  strcmp(f2.name[1], "t.rad") == 0);
        } else {
            CHECK_MSG(f2.n == 0 && notes && strstr(notes, "nothing written"), "%s: %s",
                      gn_export_target_name((gn_export_target)t), notes ? notes : "(none)");
        }
        free(notes);
    }
    CHECK(count_files(dir2) == 2);
    long la = 0, lb = 0;
    char p2[4400];
    snprintf(p2, sizeof p2, "%s/t.radiance.xml", dir2);
    char *a = slurp(path, &la), *b = slurp(p2, &lb);
    CHECK(a && b && la == lb && memcmp(a, b, (size_t)la) == 0);
    free(a);
    free(b);
    snprintf(p2, sizeof p2, "%s/t.rad", dir2);
    rad = slurp(p2, NULL);
    nv = rad ? parse_rad(rad, name, xml, up, v) : -1;
    CHECK_MSG(nv == 0 && strcmp(name, "t") == 0 && strcmp(xml, "t.radiance.xml") == 0, "%s",
              rad ? rad : "(none)");
    free(rad);

    /* 5. a Klems file (front reflection of the model, Klems Full) to RADIANCE */
    {
        gn_walter wm;
        CHECK_MSG(gn_walter_init(&wm, &p, &e) == 0, "%s", e.msg);
        gn_bsdf_src ws;
        gn_walter_src(&wm, &ws);
        gn_bxml k;
        gn_bxml_init(&k, GN_BXML_KLEMS);
        snprintf(k.name, sizeof k.name, "klems test");
        gn_klems_basis kb;
        CHECK(gn_klems_basis_named("LBNL/Klems Full", &kb, &e) == 0);
        CHECK_MSG(gn_klems_build(&k.kl[GN_PART_RF], GN_PART_RF, &ws, &kb, 4, 2, &e) == 0, "%s",
                  e.msg);
        k.has[GN_PART_RF] = 1;
        snprintf(p2, sizeof p2, "%s/klems.xml", dir);
        CHECK_MSG(gn_bxml_write(&k, p2, NULL, &e) == 0, "%s", e.msg);
        gn_bxml_free(&k);
        fresh_dir(dir2);
        gn_export_repr kr = {GN_EXPORT_XML, NULL, p2};
        char *notes = NULL;
        gn_export_files f3;
        CHECK_MSG(gn_export_repr_write(&kr, GN_EXPORT_RADIANCE, dir2, "k", NULL, &f3, &notes, &e) ==
                      0,
                  "%s", e.msg);
        CHECK(f3.n == 2 && strcmp(f3.name[1], "k.rad") == 0);
        CHECK(notes && strstr(notes, "Klems") && strstr(notes, "back reflection: not in the file"));
        free(notes);
        snprintf(path, sizeof path, "%s/k.rad", dir2);
        rad = slurp(path, NULL);
        CHECK(rad && strstr(rad, "Klems"));
        nv = rad ? parse_rad(rad, name, xml, up, v) : -1;
        CHECK(nv == 0 && strcmp(xml, "k.radiance.xml") == 0);
        free(rad);
        unlink(p2);
    }

    /* 5. a broken XML file: refused, nothing written */
    fresh_dir(dir2);
    snprintf(p2, sizeof p2, "%s/broken.xml", dir);
    FILE *f = fopen(p2, "w");
    CHECK(f != NULL);
    if (f) {
        fputs("not xml <WindowElement>\n", f);
        fclose(f);
    }
    gn_export_repr br = {GN_EXPORT_XML, NULL, p2};
    gn_err_clear(&e);
    CHECK(gn_export_repr_write(&br, GN_EXPORT_RADIANCE, dir2, "b", NULL, NULL, NULL, &e) < 0);
    fprintf(stderr, "broken xml: %s\n", e.msg);
    CHECK(strstr(e.msg, "broken.xml") != NULL);
    CHECK(count_files(dir2) == 0);
    unlink(p2);
    return check_done("test_export_files");
}
