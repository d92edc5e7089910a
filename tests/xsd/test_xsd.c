/* test_xsd.c — our LBNL XML against the official LBNL BSDF schema 1.7.7, checked by
 * xmllint --schema (the validator WINDOW's ecosystem uses), not by our own reading of it.
 *  - control: a third-party Klems file beside the schema validates, and our Klems file with
 *    a required element removed does not (so a pass means something);
 *  - a Klems Full file written by gn_bxml_write (front reflection and transmission of an
 *    exact Walter model) validates;
 *  - a TT3 file: tensor trees are a RADIANCE extension the schema does not list, so the only
 *    errors allowed are the two the extension makes (IncidentDataStructure "TensorTree3",
 *    AngleBasis inside WavelengthDataBlock); everything else in the document must be valid.
 * Registered only where the schema lies beside the clone (tests/xsd/tests.cmake). */
#include "bsdf.h"
#include "check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char dir[64];

/* xmllint's stderr for path (all of it, at most n − 1 bytes) and its exit status. */
static int lint(const char *path, char *out, size_t n)
{
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "xmllint --noout --schema '%s' '%s' 2>&1", GN_XSD, path);
    FILE *p = popen(cmd, "r");
    out[0] = 0;
    if (!p)
        return -1;
    size_t k = fread(out, 1, n - 1, p);
    out[k] = 0;
    int st = pclose(p);
    return st;
}

static void write_model(gn_bxml_kind kind, const char *name)
{
    static const gn_walter_params P = {
        GN_MODEL_WALTER, 0.02, 0.9, 0.04, 0.08, 0.08, 0.08, 0.85, 0.04, 0.15, 1.0, 1.5, 0.0};
    gn_walter w;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&w, &P, &e) == 0);
    gn_bsdf_src src;
    gn_walter_src(&w, &src);
    gn_bxml x;
    gn_bxml_init(&x, kind);
    snprintf(x.name, sizeof x.name, "test_xsd walter");
    snprintf(x.manufacturer, sizeof x.manufacturer, "gonio");
    const gn_part parts[2] = {GN_PART_RF, GN_PART_TF};
    for (int k = 0; k < 2; k++) {
        int rc;
        if (kind == GN_BXML_KLEMS) {
            gn_klems_basis b;
            CHECK(gn_klems_basis_named("LBNL/Klems Full", &b, &e) == 0);
            rc = gn_klems_build(&x.kl[parts[k]], parts[k], &src, &b, 4, 2, &e);
        } else {
            gn_ttree_opts o;
            gn_ttree_opts_default(&o);
            o.rank = 3;
            o.max_lg = 4;
            o.tolerance = 0;
            gn_ttree_init(&x.tt[parts[k]], 3);
            rc = gn_ttree_build(&x.tt[parts[k]], parts[k], &src, &o, NULL, &e);
        }
        CHECK_MSG(rc == 0, "build %s: %s", gn_part_name(parts[k]), e.msg);
        x.has[parts[k]] = 1;
    }
    char path[256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    CHECK_MSG(gn_bxml_write(&x, path, NULL, &e) == 0, "write %s: %s", path, e.msg);
    gn_bxml_free(&x);
}

/* Copy src to dst without its lines containing drop. Returns the lines dropped. */
static int copy_without(const char *src, const char *dst, const char *drop)
{
    FILE *in = fopen(src, "r"), *out = fopen(dst, "w");
    CHECK(in && out);
    int n = 0;
    if (in && out) {
        static char line[1 << 20];
        while (fgets(line, sizeof line, in)) {
            if (strstr(line, drop))
                n++;
            else
                fputs(line, out);
        }
    }
    if (in)
        fclose(in);
    if (out)
        fclose(out);
    return n;
}

/* Every line of xmllint's output is "validates", "fails to validate" or one of the two
 * errors of the tensor-tree extension. Returns the number of other lines (printed). */
static int foreign_errors(char *out)
{
    int bad = 0;
    for (char *l = strtok(out, "\n"); l; l = strtok(NULL, "\n")) {
        if (strstr(l, "fails to validate") || strstr(l, " validates"))
            continue;
        if (strstr(l, "IncidentDataStructure") && strstr(l, "'TensorTree3'"))
            continue;
        if (strstr(l, "element AngleBasis") && strstr(l, "This element is not expected"))
            continue;
        fprintf(stderr, "test_xsd: unexpected: %s\n", l);
        bad++;
    }
    return bad;
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/gn_test_xsd_XXXXXX");
    CHECK(mkdtemp(dir) != NULL);
    static char out[1 << 16];
    char p[256], q[256];

    /* control: a third party's Klems file validates */
    snprintf(p, sizeof p, "%s/2011-SA1-Small-CommaSeparated.XML", GN_XSD_DIR);
    CHECK_MSG(lint(p, out, sizeof out) == 0 && strstr(out, "validates"), "control %s: %s", p, out);

    /* our Klems Full file validates */
    write_model(GN_BXML_KLEMS, "klems.xml");
    snprintf(p, sizeof p, "%s/klems.xml", dir);
    CHECK_MSG(lint(p, out, sizeof out) == 0 && strstr(out, " validates"), "klems: %s", out);

    /* control: without its required WindowElementType it does not */
    snprintf(q, sizeof q, "%s/klems-notype.xml", dir);
    CHECK(copy_without(p, q, "<WindowElementType>") == 1);
    CHECK_MSG(lint(q, out, sizeof out) != 0 && strstr(out, "fails to validate"),
              "no WindowElementType validated: %s", out);

    /* TT3: only the tensor-tree extension's two errors */
    write_model(GN_BXML_TT3, "tt3.xml");
    snprintf(p, sizeof p, "%s/tt3.xml", dir);
    int st = lint(p, out, sizeof out);
    CHECK_MSG(st != 0 && strstr(out, "'TensorTree3'"), "tt3: expected the extension's errors: %s",
              out);
    CHECK(foreign_errors(out) == 0);

    snprintf(p, sizeof p, "rm -rf '%s'", dir);
    CHECK(system(p) == 0);
    return check_done("test_xsd");
}
