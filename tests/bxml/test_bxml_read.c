/* test_bxml_read.c — BSDF XML files written by this test in the styles of the real ones
 * (WINDOW's comma-separated Klems with an in-file basis, a tab-separated Klems Full, a
 * TT3 like RADIANCE's testBSDF.xml, a TT4, a file with a junk first line, files with wrong
 * value counts, unknown bases and missing elements): load, and query through gn_bxml_eval
 * (bsdfquery's argument order: the second vector fills RADIANCE's incident slot) against
 * values worked out by hand from the text — patch indices counted from the band tables,
 * tree cells from disk2square by hand; "Reflection Front" lands in rb and is read from the
 * back. Round trip of a tree: write → read gives the same printed %.4g text and values. */
#include "bsdf.h"
#include "check.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[64];

static const char *write_file(const char *name, const char *text)
{
    static char path[256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (f) {
        fputs(text, f);
        fclose(f);
    }
    return path;
}

static void pol(double th, double ph, double v[3])
{
    double t = th * M_PI / 180, p = ph * M_PI / 180;
    v[0] = sin(t) * cos(p);
    v[1] = sin(t) * sin(p);
    v[2] = cos(t);
}

static double q(const gn_bxml *x, double ta, double pa, double tb, double pb)
{
    double a[3], b[3];
    pol(ta, pa, a);
    pol(tb, pb, b);
    return gn_bxml_eval(x, a, b);
}

static const char head[] =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<WindowElement xmlns=\"http://windows.lbl.gov\" "
    "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\">\n"
    "<WindowElementType>System</WindowElementType>\n"
    "<FileType>BSDF</FileType>\n"
    "<Optical>\n<Layer>\n"
    "\t<Material>\n\t\t<Name>Test</Name>\n\t\t<Manufacturer>Us</Manufacturer>\n"
    "\t\t<Thickness unit=\"centimeter\">0.25</Thickness>\n\t</Material>\n";
static const char tail[] = "</Layer>\n</Optical>\n</WindowElement>\n";

/* A WavelengthData block. */
static void block(char *s, size_t n, const char *wl, const char *dirn, const char *bases,
                  const char *data)
{
    snprintf(s, n,
             "\t<WavelengthData>\n\t\t<LayerNumber>System</LayerNumber>\n"
             "\t\t<Wavelength unit=\"Integral\">%s</Wavelength>\n"
             "\t\t<WavelengthDataBlock>\n"
             "\t\t\t<WavelengthDataDirection>%s</WavelengthDataDirection>\n%s"
             "\t\t\t<ScatteringDataType>BTDF</ScatteringDataType>\n"
             "\t\t\t<ScatteringData>%s</ScatteringData>\n"
             "\t\t</WavelengthDataBlock>\n\t</WavelengthData>\n",
             wl, dirn, bases, data);
}

static int read_ok(const char *path, gn_bxml *x)
{
    gn_err e;
    gn_err_clear(&e);
    int rc = gn_bxml_read(path, x, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    return rc;
}

static void read_fails(const char *path, int code, const char *what1, const char *what2)
{
    gn_bxml x;
    gn_err e;
    gn_err_clear(&e);
    int rc = gn_bxml_read(path, &x, &e);
    CHECK_MSG(rc == code, "%s: rc %d, want %d (%s)", path, rc, code, e.msg);
    CHECK_MSG(strstr(e.msg, what1) != NULL, "want \"%s\" in \"%s\"", what1, e.msg);
    CHECK_MSG(!what2 || strstr(e.msg, what2) != NULL, "want \"%s\" in \"%s\"", what2, e.msg);
    CHECK(strchr(e.msg, '\n') == NULL); /* one line */
}

static const char kbasis7[] =
    "\t<DataDefinition>\n\t\t<IncidentDataStructure>Columns</IncidentDataStructure>\n"
    "\t\t<AngleBasis>\n\t\t\t<AngleBasisName>Test 7</AngleBasisName>\n"
    "\t\t\t<AngleBasisBlock><Theta>0</Theta><nPhis>1</nPhis><ThetaBounds><LowerTheta>0</LowerTheta>"
    "<UpperTheta>30</UpperTheta></ThetaBounds></AngleBasisBlock>\n"
    "\t\t\t<AngleBasisBlock><Theta>45</Theta><ThetaBounds><LowerTheta>30</LowerTheta>"
    "<UpperTheta>60</UpperTheta></ThetaBounds><nPhis>2</nPhis></AngleBasisBlock>\n"
    "\t\t\t<AngleBasisBlock><Theta>75</Theta><ThetaBounds><LowerTheta>60</LowerTheta>"
    "<UpperTheta>90</UpperTheta></ThetaBounds><nPhis>4</nPhis></AngleBasisBlock>\n"
    "\t\t</AngleBasis>\n\t</DataDefinition>\n";

/* WINDOW style: comma-separated, trailing commas, a basis defined in the file; values
 * v(o, i) = 10·o + i + 1 (row o = outgoing patch). "Transmission Front" → tb. */
static void test_klems_comma(void)
{
    char data[4096], blk[8192], doc[16384];
    size_t n = 0;
    n += (size_t)snprintf(data + n, sizeof data - n, "\n");
    for (int o = 0; o < 7; o++) {
        for (int i = 0; i < 7; i++)
            n += (size_t)snprintf(data + n, sizeof data - n, "%d,%s", 10 * o + i + 1,
                                  i < 6 ? "   " : "");
        n += (size_t)snprintf(data + n, sizeof data - n, "\n");
    }
    block(blk, sizeof blk, "Visible", "Transmission Front",
          "\t\t\t<ColumnAngleBasis>Test 7</ColumnAngleBasis>\n"
          "\t\t\t<RowAngleBasis>Test 7</RowAngleBasis>\n",
          data);
    snprintf(doc, sizeof doc, "%s%s%s%s", head, kbasis7, blk, tail);
    gn_bxml x;
    if (read_ok(write_file("comma.xml", doc), &x))
        return;
    CHECK(x.kind == GN_BXML_KLEMS && !x.has[GN_PART_RF] && !x.has[GN_PART_RB] &&
          !x.has[GN_PART_TF] && x.has[GN_PART_TB]);
    CHECK(x.kl[GN_PART_TB].in.n == 7 && x.kl[GN_PART_TB].out.nbands == 3 &&
          x.kl[GN_PART_TB].in.theta_lo[2] == 60);
    CHECK(x.thickness_mm == 2.5 && strcmp(x.name, "Test") == 0 &&
          strcmp(x.manufacturer, "Us") == 0);
    /* i = a (front, θ 45 φ 0: band 1, patch 1), o = b (back, θ 170 φ 90): RADIANCE's
     * incident slot is b, back-incident patch of −b (θ 10: patch 0) → v(1, 0) = 11 */
    CHECK_NEAR(q(&x, 45, 0, 170, 90), 11, 1e-12, 0);
    /* a θ 75 φ 100: band 2, round(100·4/360) = 1 → patch 4; −b of (130, 0) is θ 50 φ 180:
     * band 1, patch 2 → v(4, 2) = 43 */
    CHECK_NEAR(q(&x, 75, 100, 130, 0), 43, 1e-12, 0);
    /* the other order: tf is missing, RADIANCE falls back to tb and its reciprocal lookup */
    CHECK_NEAR(q(&x, 170, 90, 45, 0), 11, 1e-12, 0);
    /* no reflection in the file */
    CHECK(q(&x, 45, 0, 30, 90) == 0);
    CHECK(q(&x, 135, 0, 150, 90) == 0);
    gn_bxml_free(&x);
}

/* Tab-separated Klems Full, "Reflection Front" → rb, preceded by a Solar block with a
 * wrong value count that must be read past; v(o, i) = 0.5 + 0.001·o + 0.00001·i. */
static void test_klems_tab(void)
{
    size_t cap = 145 * 145 * 12 + 4096;
    char *data = malloc(cap), *doc = malloc(cap + 16384), blk1[4096];
    char *blk2 = malloc(cap + 4096);
    size_t n = 0;
    n += (size_t)snprintf(data + n, cap - n, "\n");
    for (int o = 0; o < 145; o++) {
        for (int i = 0; i < 145; i++)
            n += (size_t)snprintf(data + n, cap - n, "%s%.5f", i ? "\t" : "\t\t\t",
                                  0.5 + 0.001 * o + 0.00001 * i);
        n += (size_t)snprintf(data + n, cap - n, "\n");
    }
    const char *kb = "\t\t\t<ColumnAngleBasis>LBNL/Klems Full</ColumnAngleBasis>\n"
                     "\t\t\t<RowAngleBasis>LBNL/Klems Full</RowAngleBasis>\n";
    block(blk1, sizeof blk1, "Solar", "Reflection Back", kb, "1 2 3");
    block(blk2, cap + 4096, "Visible", "Reflection Front", kb, data);
    snprintf(doc, cap + 16384,
             "%s\t<DataDefinition>\n\t\t<IncidentDataStructure>Columns"
             "</IncidentDataStructure>\n\t</DataDefinition>\n%s%s%s",
             head, blk1, blk2, tail);
    gn_bxml x;
    if (!read_ok(write_file("tab.xml", doc), &x)) {
        CHECK(x.has[GN_PART_RB] && !x.has[GN_PART_RF] && !x.has[GN_PART_TF] && !x.has[GN_PART_TB]);
        /* both back: incident slot b, back-incident patch of −b; outgoing a, back-exiting
         * patch of (ax, ay, −az). a = (150, 100) → θ 30 φ 100: band 3 from 25, 100·20/360 =
         * 5.6 → 6 → 31; b = (130, 10) → −b θ 50 φ 190: band 5 from 69, 190·24/360 = 12.7 → 13
         * → 82. v(31, 82) = 0.5 + 0.031 + 0.00082 */
        CHECK_NEAR(q(&x, 150, 100, 130, 10), 0.53182, 1e-6, 0);
        /* normal incidence from the back onto patch 0 in both slots */
        CHECK_NEAR(q(&x, 180, 0, 180, 0), 0.5, 1e-6, 0);
        /* reflection on the front side is not in the file: 0 */
        CHECK(q(&x, 30, 100, 50, 190) == 0);
        gn_bxml_free(&x);
    }
    /* the same with only 4 values (like 2011-SA1-Small): the count is reported */
    block(blk2, cap + 4096, "Visible", "Reflection Front", kb, "\n2.06,   0.01,\n0.01,   2.03,\n");
    snprintf(doc, cap + 16384,
             "%s\t<DataDefinition>\n\t\t<IncidentDataStructure>Columns"
             "</IncidentDataStructure>\n\t</DataDefinition>\n%s%s",
             head, blk2, tail);
    /* ScatteringData is on line 23 of this document (11 head, 3 DataDefinition, 9) */
    read_fails(write_file("short.xml", doc), GN_EFORMAT, "short.xml:23:", "4 values");
    read_fails(write_file("short.xml", doc), GN_EFORMAT, "21025", "Reflection Front");
    /* an unknown basis */
    block(blk2, cap + 4096, "Visible", "Reflection Front",
          "\t\t\t<ColumnAngleBasis>LBNL/Klems Eighth</ColumnAngleBasis>\n"
          "\t\t\t<RowAngleBasis>LBNL/Klems Full</RowAngleBasis>\n",
          "1");
    snprintf(doc, cap + 16384,
             "%s\t<DataDefinition>\n\t\t<IncidentDataStructure>Columns"
             "</IncidentDataStructure>\n\t</DataDefinition>\n%s%s",
             head, blk2, tail);
    read_fails(write_file("eighth.xml", doc), GN_ENOTFOUND, "LBNL/Klems Eighth",
               "ColumnAngleBasis");
    free(data);
    free(doc);
    free(blk2);
}

static const char tt3def[] = "\t<DataDefinition>\n\t\t<IncidentDataStructure>TensorTree3"
                             "</IncidentDataStructure>\n\t</DataDefinition>\n";
static const char scb[] = "\t\t\t<AngleBasis>LBNL/Shirley-Chiu</AngleBasis>\n";

/* A TT3 like testBSDF.xml: "Reflection Back" → rf; children with dimension-0 bit set are
 * { 0 } (the unused half). */
static void test_tt3(void)
{
    const char *tree = "\n{\n    { 2 }\n    { 0 }\n    { 10 11 12 13 14 15 16 17 }\n    { 0 }\n"
                       "    { 4.0000000 }\n    { 0.000e+00 }\n    { 6 }\n    { 0 }\n}\n\t\t\t";
    char blk[4096], doc[8192];
    block(blk, sizeof blk, "Visible", "Reflection Back", scb, tree);
    snprintf(doc, sizeof doc, "%s%s%s%s", head, tt3def, blk, tail);
    gn_bxml x;
    if (read_ok(write_file("tt3.xml", doc), &x))
        return;
    CHECK(x.kind == GN_BXML_TT3 && x.has[GN_PART_RF] && x.tt[GN_PART_RF].nnodes == 9);
    /* incident slot b = (20, 180): pos0 = 0.5 − 1e-6 − 0.5 sin 20° = 0.329 (lower half), no
     * turn (−b points along +x). a = (30, 10): disk (0.492, 0.087), r 0.5 at 10° → region 1,
     * square (0.75, 0.556): dimensions 1 and 2 upper → child 6 */
    CHECK(q(&x, 30, 10, 20, 180) == 6);
    CHECK(q(&x, 30, 100, 20, 180) == 4); /* square (0.444, 0.75) → child 4 */
    CHECK(q(&x, 30, 190, 20, 180) == 2); /* region 3: square (0.25, 0.444) → child 0 */
    /* a = (40, 350): r 0.643 at −10°, square (0.821, 0.429) → child 2, inside it
     * (0.643, 0.857) → i1 = 1, i2 = 1; pos0 0.329 → inside 0.658 → i0 = 1: index 7 → 17 */
    CHECK(q(&x, 40, 350, 20, 180) == 17);
    /* b = (50, 180): pos0 = 0.5 − 1e-6 − 0.383 = 0.117 → inside 0.234 → i0 = 0: index 3 */
    CHECK(q(&x, 40, 350, 50, 180) == 13);
    /* the same pair turned about z together: b at φ 0 turns a by −atan2(0, −sin θ) = −π, so
     * a at (40, 170) reads the cell of (40, 350) */
    CHECK(q(&x, 40, 170, 50, 0) == 13);
    /* normal incidence in the incident slot: RADIANCE's (0.5 − FTINY) keeps it in the lower
     * half, and atan2(−0, −0) = −π turns a by π: (30, 10) reads the cell of (30, 190) */
    CHECK(q(&x, 30, 10, 0, 0) == 2);
    /* the back side has no data */
    CHECK(q(&x, 150, 10, 160, 180) == 0);
    gn_bxml_free(&x);

    /* an error in the tree text names the file's line: ScatteringData starts on line 22,
     * the bad leaf one line down */
    block(blk, sizeof blk, "Visible", "Reflection Back", scb, "\n{\n  1 2 3\n}\n");
    snprintf(doc, sizeof doc, "%s%s%s%s", head, tt3def, blk, tail);
    read_fails(write_file("badtree.xml", doc), GN_EFORMAT, "badtree.xml:23:", "3 values");
    /* a tree block without the Shirley-Chiu basis */
    block(blk, sizeof blk, "Visible", "Reflection Back", "", "{ 1 }");
    snprintf(doc, sizeof doc, "%s%s%s%s", head, tt3def, blk, tail);
    read_fails(write_file("nobasis.xml", doc), GN_EFORMAT, "LBNL/Shirley-Chiu", "Reflection Back");
}

/* A TT4 leaf of 16: "Transmission Back" → tf; index = 8·i0 + 4·i1 + 2·i2 + i3, value k+1. */
static void test_tt4(void)
{
    char blk[4096], doc[8192];
    block(blk, sizeof blk, "Visible", "Transmission Back", scb,
          "{ 1 2 3 4 5 6 7 8\n 9 10 11 12 13 14 15 16 }");
    snprintf(doc, sizeof doc,
             "%s\t<DataDefinition>\n\t\t<IncidentDataStructure>TensorTree4"
             "</IncidentDataStructure>\n\t</DataDefinition>\n%s%s",
             head, blk, tail);
    gn_bxml x;
    if (read_ok(write_file("tt4.xml", doc), &x))
        return;
    CHECK(x.kind == GN_BXML_TT4 && x.has[GN_PART_TF] && !x.has[GN_PART_TB]);
    /* incident slot b = (30, 200) front: −b disk (0.470, 0.171), r 0.5 at 20° → square
     * (0.75, 0.611): i0 = 1, i1 = 1; outgoing a = (150, 100): disk (−0.087, 0.492) → region 2,
     * square (0.444, 0.75): i2 = 0, i3 = 1 → index 13 → 14 */
    CHECK(q(&x, 150, 100, 30, 200) == 14);
    /* the other order: tb absent → tf, whose transmission swap gives the same cell */
    CHECK(q(&x, 30, 200, 150, 100) == 14);
    CHECK(q(&x, 30, 200, 40, 100) == 0); /* reflection: none */
    gn_bxml_free(&x);
}

static void test_errors(void)
{
    char doc[8192], blk[2048];
    block(blk, sizeof blk, "Visible", "Reflection Back", scb, "{ 1 }");
    snprintf(doc, sizeof doc, "Recover using: /usr/bin/genBSDF -recover /tmp/x\n%s%s%s%s", head,
             tt3def, blk, tail);
    read_fails(write_file("junk.xml", doc), GN_EFORMAT, "junk.xml:1:", "not an XML document");
    snprintf(doc, sizeof doc, "%s%s%s", head, tt3def, tail);
    read_fails(write_file("nodata.xml", doc), GN_EFORMAT, "Visible", "Layer");
    read_fails(write_file("malformed.xml", "<?xml version=\"1.0\"?>\n<WindowElement>\n<Optical>\n"
                                           "</WindowElement>\n"),
               GN_EFORMAT, "malformed.xml:5:", "XML");
    read_fails(write_file("nolayer.xml", "<?xml version=\"1.0\"?>\n<WindowElement "
                                         "xmlns=\"http://windows.lbl.gov\">\n<FileType>BSDF"
                                         "</FileType>\n</WindowElement>\n"),
               GN_EFORMAT, "Optical/Layer", "nolayer.xml:2:");
    read_fails(write_file("prefix.xml", "<?xml version=\"1.0\"?>\n<w:WindowElement "
                                        "xmlns:w=\"http://windows.lbl.gov\"/>\n"),
               GN_EFORMAT, "WindowElement", "default namespace");
    read_fails(write_file("nonbsdf.xml", "<WindowElement><FileType>Non-BSDF</FileType>"
                                         "<Optical><Layer/></Optical></WindowElement>"),
               GN_EFORMAT, "Non-BSDF", "nonbsdf.xml:1:");
    read_fails(write_file("noids.xml", "<WindowElement><Optical><Layer><DataDefinition/>"
                                       "</Layer></Optical></WindowElement>"),
               GN_EFORMAT, "IncidentDataStructure", "noids.xml:1:");
    snprintf(doc, sizeof doc,
             "%s\t<DataDefinition><IncidentDataStructure>Rows3"
             "</IncidentDataStructure></DataDefinition>\n%s",
             head, tail);
    read_fails(write_file("rows3.xml", doc), GN_EFORMAT, "Rows3", "rows3.xml:12:");
    read_fails(dir, GN_EINVAL, dir, "regular");
    gn_bxml x;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_bxml_read("/nonexistent/a.xml", &x, &e) != 0 && strstr(e.msg, "/nonexistent/a.xml"));
}

/* Our writer → our reader: the same printed tree text and values. */
static void test_roundtrip(void)
{
    gn_bxml x;
    gn_bxml_init(&x, GN_BXML_TT3);
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_ttree_parse(&x.tt[GN_PART_TB], 3,
                         "{ { 0.123456 1.5e-7 2 3.14159 0 7 8 9 } {0} { 0.5 } {0} { 1e3 } {0} "
                         "{ 0.333333333 } {0} }",
                         "t", 1, &e) == 0);
    CHECK(gn_ttree_parse(&x.tt[GN_PART_RF], 3, "{ 0.25 }", "t", 1, &e) == 0);
    x.has[GN_PART_TB] = x.has[GN_PART_RF] = 1;
    snprintf(x.name, sizeof x.name, "round <trip> & \"quotes\"");
    const char *path = write_file("rt.xml", "");
    long long bytes = 0;
    CHECK_MSG(gn_bxml_write(&x, path, &bytes, &e) == 0, "%s", e.msg);
    CHECK(bytes > 500);
    gn_bxml y;
    if (read_ok(path, &y))
        return;
    CHECK(y.kind == GN_BXML_TT3 && y.has[GN_PART_TB] && y.has[GN_PART_RF] && !y.has[GN_PART_TF] &&
          !y.has[GN_PART_RB] && strcmp(y.name, x.name) == 0);
    for (int p = 0; p < 4; p++) {
        if (!x.has[p])
            continue;
        char *a = gn_ttree_text(&x.tt[p], NULL), *b = gn_ttree_text(&y.tt[p], NULL);
        CHECK(a && b && strcmp(a, b) == 0);
        /* every value read is the printed one */
        CHECK(y.tt[p].nval == x.tt[p].nval);
        int same = 0;
        for (size_t k = 0; k < y.tt[p].nval && k < x.tt[p].nval; k++) {
            char buf[32];
            snprintf(buf, sizeof buf, "%.4g", (double)x.tt[p].val[k]);
            same += y.tt[p].val[k] == strtof(buf, NULL);
        }
        CHECK(same == (int)x.tt[p].nval);
        free(a);
        free(b);
    }
    /* only two WavelengthData blocks were written */
    FILE *f = fopen(path, "r");
    char line[4096];
    int nwd = 0;
    while (f && fgets(line, sizeof line, f))
        nwd += strstr(line, "<WavelengthData>") != NULL;
    if (f)
        fclose(f);
    CHECK(nwd == 2);
    gn_bxml_free(&x);
    gn_bxml_free(&y);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/gonio-bxml-read-XXXXXX");
    CHECK(mkdtemp(dir) != NULL);
    test_klems_comma();
    test_klems_tab();
    test_tt3();
    test_tt4();
    test_errors();
    test_roundtrip();
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(system(cmd) == 0);
    return check_done("test_bxml_read");
}
