/* test_bxml_cli.c — `gonio eval` on BSDF XML files written by the test: a Klems file with an
 * in-file 7-patch basis (values 10·o + i + 1) queried at pairs whose patches are counted by
 * hand, with four angles and with '-' on stdin, a file recognised by content (no .xml
 * extension), and the error path: a junk first line, a truncated matrix, a missing file
 * (exit 1, one line on stderr naming the file and the problem), bad angles (exit 2). */
#include "check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#ifndef GONIO
#define GONIO GN_BINARY_DIR "/cli/gonio"
#endif

static char dir[64];

static int sh(const char *cmd)
{
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void put(const char *name, const char *text)
{
    char p[256];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    CHECK(f != NULL);
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* The file's text, NUL-terminated, in buf. */
static const char *slurp(const char *name, char *buf, size_t n)
{
    char p[256];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    buf[0] = 0;
    FILE *f = fopen(p, "r");
    if (f) {
        size_t k = fread(buf, 1, n - 1, f);
        buf[k] = 0;
        fclose(f);
    }
    return buf;
}

static int count_lines(const char *s)
{
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/gonio-bxml-cli-XXXXXX");
    CHECK(mkdtemp(dir) != NULL);
    char doc[16384], data[4096], cmd[1024], out[4096];
    size_t n = 0;
    for (int o = 0; o < 7; o++) {
        for (int i = 0; i < 7; i++)
            n += (size_t)snprintf(data + n, sizeof data - n, "%d, ", 10 * o + i + 1);
        n += (size_t)snprintf(data + n, sizeof data - n, "\n");
    }
    const char *blocks =
        "<AngleBasisBlock><Theta>0</Theta><ThetaBounds><LowerTheta>0</LowerTheta><UpperTheta>30"
        "</UpperTheta></ThetaBounds><nPhis>1</nPhis></AngleBasisBlock>\n"
        "<AngleBasisBlock><Theta>45</Theta><ThetaBounds><LowerTheta>30</LowerTheta><UpperTheta>60"
        "</UpperTheta></ThetaBounds><nPhis>2</nPhis></AngleBasisBlock>\n"
        "<AngleBasisBlock><Theta>75</Theta><ThetaBounds><LowerTheta>60</LowerTheta><UpperTheta>90"
        "</UpperTheta></ThetaBounds><nPhis>4</nPhis></AngleBasisBlock>\n";
    snprintf(doc, sizeof doc,
             "<?xml version=\"1.0\"?>\n<WindowElement xmlns=\"http://windows.lbl.gov\">\n"
             "<FileType>BSDF</FileType>\n<Optical><Layer>\n<DataDefinition>"
             "<IncidentDataStructure>Columns</IncidentDataStructure>\n<AngleBasis>"
             "<AngleBasisName>T7</AngleBasisName>\n%s</AngleBasis></DataDefinition>\n"
             "<WavelengthData><Wavelength unit=\"Integral\">Visible</Wavelength>\n"
             "<WavelengthDataBlock><WavelengthDataDirection>Transmission Front"
             "</WavelengthDataDirection>\n<ColumnAngleBasis>T7</ColumnAngleBasis>"
             "<RowAngleBasis>T7</RowAngleBasis>\n<ScatteringData>\n%s</ScatteringData>\n"
             "</WavelengthDataBlock></WavelengthData>\n</Layer></Optical></WindowElement>\n",
             blocks, data);
    put("k.xml", doc);
    put("k.bsdf", doc); /* recognised by its leading '<' */

    /* i = (45, 0) front → outgoing patch 1; o = (170, 90) back → incident slot, patch of −o
     * (θ 10) = 0: v(1, 0) = 11. i = (75, 100) → patch 4, o = (130, 0) → −o θ 50 φ 180 →
     * patch 2: v(4, 2) = 43. */
    snprintf(cmd, sizeof cmd, "%s eval %s/k.xml 45 0 170 90 > %s/o1", GONIO, dir, dir);
    CHECK(sh(cmd) == 0);
    CHECK(strcmp(slurp("o1", out, sizeof out), "11\n") == 0);
    snprintf(cmd, sizeof cmd, "%s eval %s/k.bsdf 75 100 130 0 > %s/o2", GONIO, dir, dir);
    CHECK(sh(cmd) == 0);
    CHECK(strcmp(slurp("o2", out, sizeof out), "43\n") == 0);
    snprintf(cmd, sizeof cmd,
             "printf '45 0 170 90\\n# comment\\n\\n75 100 130 0\\n170 90 45 0\\n30 0 30 180\\n' | "
             "%s eval %s/k.xml - > %s/o3",
             GONIO, dir, dir);
    CHECK(sh(cmd) == 0);
    /* the third line is the reverse pair (tf absent → tb, reciprocal lookup); the last is
     * front reflection, which the file does not have */
    CHECK_MSG(strcmp(slurp("o3", out, sizeof out), "11\n43\n11\n0\n") == 0, "got \"%s\"", out);

    /* errors: exit 1 and one line naming the file and the problem */
    char junk[17000];
    snprintf(junk, sizeof junk, "Recover using: genBSDF -recover /tmp/x\n%s", doc);
    put("junk.xml", junk);
    snprintf(cmd, sizeof cmd, "%s eval %s/junk.xml 0 0 0 0 > /dev/null 2> %s/e1", GONIO, dir, dir);
    CHECK(sh(cmd) == 1);
    slurp("e1", out, sizeof out);
    CHECK_MSG(strstr(out, "junk.xml:1: not an XML document") != NULL && count_lines(out) == 1,
              "stderr \"%s\"", out);
    char *cut = strstr(doc, "11, ");
    if (cut)
        strcpy(cut, "11 </ScatteringData></WavelengthDataBlock></WavelengthData></Layer>"
                    "</Optical></WindowElement>\n");
    put("short.xml", doc);
    snprintf(cmd, sizeof cmd, "%s eval %s/short.xml 0 0 0 0 > /dev/null 2> %s/e2", GONIO, dir, dir);
    CHECK(sh(cmd) == 1);
    slurp("e2", out, sizeof out);
    CHECK_MSG(strstr(out, "short.xml:") && strstr(out, "values") && strstr(out, "need 49") &&
                  count_lines(out) == 1,
              "stderr \"%s\"", out);
    snprintf(cmd, sizeof cmd, "%s eval %s/none.xml 0 0 0 0 > /dev/null 2> %s/e3", GONIO, dir, dir);
    CHECK(sh(cmd) == 1);
    slurp("e3", out, sizeof out);
    CHECK(strstr(out, "none.xml") != NULL && count_lines(out) == 1);
    snprintf(cmd, sizeof cmd, "%s eval %s/k.xml 200 0 0 0 2> /dev/null", GONIO, dir);
    CHECK(sh(cmd) == 2);
    snprintf(cmd, sizeof cmd, "%s eval --help | grep -q 'BSDF XML'", GONIO);
    CHECK(sh(cmd) == 0);

    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(sh(cmd) == 0);
    return check_done("test_bxml_cli");
}
