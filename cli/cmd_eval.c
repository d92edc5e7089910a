/* cmd_eval.c — `gonio eval REPR θi φi θo φo` and `gonio eval REPR -`: evaluate a
 * representation at one direction pair, or at every "θi φi θo φo" line of stdin, printing
 * the BSDF in sr⁻¹ one value per line with round-trip precision. REPR is a Walter fit written
 * by `gonio fit walter --out` (angles in pab-opto degrees, θ > 90: back side) or an
 * LBNL/RADIANCE BSDF XML file (tensor tree or Klems; recognised by a first non-blank '<' or
 * the extension .xml), whose angles are in the file's own frame: (θ, φ) → (sin θ cos φ,
 * sin θ sin φ, cos θ), both directions pointing away from the surface, and the value is the
 * one RADIANCE's bsdfquery prints for the vector pair "i o" (gn_bxml_eval). */
#include "cli.h"
#include "fit.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const char usage_text[] =
    "usage: gonio eval REPR THETA_I PHI_I THETA_O PHI_O\n"
    "       gonio eval REPR -      (lines \"THETA_I PHI_I THETA_O PHI_O\" on stdin)\n"
    "  Print the BSDF value (1/sr) of a representation at each direction pair; angles in\n"
    "  degrees, theta 0-180 (> 90 is the back side), both directions away from the surface.\n"
    "  REPR is FIT.json (a Walter fit, pab-opto angles) or a BSDF XML file (LBNL WindowElement:\n"
    "  RADIANCE tensor tree or Klems; detected by a leading '<' or the .xml extension) whose\n"
    "  angles are in the file's frame, v = (sin t cos p, sin t sin p, cos t); the value is the\n"
    "  one RADIANCE's bsdfquery prints for the input line \"i o\" (printed here unrounded).\n";

/* A loaded representation. */
typedef struct repr {
    int is_xml;
    gn_walter m;
    gn_bxml x;
} repr;

/* XML by content (first non-blank byte '<') or by extension. */
static int looks_xml(const char *path)
{
    size_t n = strlen(path);
    if (n >= 4 && strcasecmp(path + n - 4, ".xml") == 0)
        return 1;
    FILE *f = gn_fopen_regular(path, NULL); /* never blocks on a FIFO */
    if (!f)
        return 0;
    int c;
    while ((c = fgetc(f)) != EOF && isspace(c))
        ;
    fclose(f);
    return c == '<';
}

static int angle(const char *s, double lo, double hi, double *v)
{
    char *end;
    double x = strtod(s, &end);
    if (end == s || *end || !(x >= lo && x <= hi))
        return -1;
    *v = x;
    return 0;
}

static double value(const repr *r, double ti, double pi, double to, double po)
{
    double i[3], o[3];
    gn_dir_from_pab(ti, pi, i);
    gn_dir_from_pab(to, po, o);
    return r->is_xml ? gn_bxml_eval(&r->x, i, o) : gn_walter_value(&r->m, i, o);
}

static void repr_free(repr *r)
{
    if (r->is_xml)
        gn_bxml_free(&r->x);
}

int cmd_eval(int argc, char **argv)
{
    const char *pos[8];
    int npos = 0;
    int rc = cli_parse(argc, argv, 2, NULL, 0, pos, 8, &npos, usage_text);
    if (rc)
        return rc;
    if (npos != 2 && npos != 5)
        return cli_usage("eval", usage_text, "expected REPR and four angles, or REPR -");
    if (npos == 2 && strcmp(pos[1], "-") != 0)
        return cli_usage("eval", usage_text, "expected four angles or '-'");
    double a[4];
    if (npos == 5)
        for (int k = 0; k < 4; k++)
            if (angle(pos[1 + k], k % 2 ? -1e6 : 0, k % 2 ? 1e6 : 180, &a[k]))
                return cli_usage("eval", usage_text, "angles: theta in 0..180, phi finite");
    gn_err e;
    gn_err_clear(&e);
    repr r;
    memset(&r, 0, sizeof r);
    r.is_xml = looks_xml(pos[0]);
    if (r.is_xml ? gn_bxml_read(pos[0], &r.x, &e) : gn_fit_json_load(pos[0], &r.m, NULL, &e))
        return cli_fail("eval", &e);
    char buf[64];
    if (npos == 5) {
        printf("%s\n", gn_fmt_double(buf, sizeof buf, value(&r, a[0], a[1], a[2], a[3])));
        repr_free(&r);
        return CLI_OK;
    }
    char line[1024];
    long ln = 0;
    while (fgets(line, sizeof line, stdin)) {
        ln++;
        char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '\n' || *p == '\0' || *p == '#')
            continue;
        double ti, pi, to, po;
        char extra;
        if (sscanf(p, "%lf %lf %lf %lf %c", &ti, &pi, &to, &po, &extra) != 4 || !(ti >= 0) ||
            !(ti <= 180) || !(to >= 0) || !(to <= 180) || !isfinite(pi) || !isfinite(po)) {
            gn_err_set(&e, GN_EFORMAT, "stdin:%ld: expected \"theta_i phi_i theta_o phi_o\"", ln);
            repr_free(&r);
            return cli_fail("eval", &e);
        }
        printf("%s\n", gn_fmt_double(buf, sizeof buf, value(&r, ti, pi, to, po)));
    }
    repr_free(&r);
    return fflush(stdout) == 0 ? CLI_OK : CLI_FAIL;
}
