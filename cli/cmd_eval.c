/* cmd_eval.c — `gonio eval REPR θi φi θo φo` and `gonio eval REPR -`: evaluate a
 * representation at one direction pair, or at every "θi φi θo φo" line of stdin, printing
 * the BSDF in sr⁻¹ one value per line with round-trip precision. REPR is a Walter fit written
 * by `gonio fit walter --out` or an interpolant written by `gonio interp -o` (angles in
 * pab-opto degrees, θ > 90: back side), or an LBNL/RADIANCE BSDF XML file (tensor tree or
 * Klems; recognised by a first non-blank '<'; post/repr.c tells the kinds apart), whose angles are in the file's own frame: (θ, φ) → (sin θ cos φ,
 * sin θ sin φ, cos θ), both directions pointing away from the surface, and the value is the
 * one RADIANCE's bsdfquery prints for the vector pair "i o" (gn_bxml_eval). */
#include "cli.h"
#include "post.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage_text[] =
    "usage: gonio eval REPR THETA_I PHI_I THETA_O PHI_O\n"
    "       gonio eval REPR -      (lines \"THETA_I PHI_I THETA_O PHI_O\" on stdin)\n"
    "  Print the BSDF value (1/sr) of a representation at each direction pair; angles in\n"
    "  degrees, theta 0-180 (> 90 is the back side), both directions away from the surface.\n"
    "  REPR is FIT.json (a Walter fit) or INTERP (gonio interp -o), both in pab-opto angles, or\n"
    "  a BSDF XML file (LBNL WindowElement: RADIANCE tensor tree or Klems) whose\n"
    "  angles are in the file's frame, v = (sin t cos p, sin t sin p, cos t); the value is the\n"
    "  one RADIANCE's bsdfquery prints for the input line \"i o\" (printed here unrounded).\n";

static int angle(const char *s, double lo, double hi, double *v)
{
    char *end;
    double x = strtod(s, &end);
    if (end == s || *end || !(x >= lo && x <= hi))
        return -1;
    *v = x;
    return 0;
}

/* An XML file is queried in its own frame; a fit or an interpolant in the pab-opto frame. */
static double value(const gn_repr *r, double ti, double pi, double to, double po)
{
    double i[3], o[3];
    gn_dir_from_pab(ti, pi, i);
    gn_dir_from_pab(to, po, o);
    return r->kind == GN_REPR_XML ? gn_bxml_eval(r->x, i, o) : gn_repr_eval(r, i, o);
}

static void repr_free(gn_repr *r)
{
    gn_repr_close(r);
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
    gn_repr r;
    if (gn_repr_open(pos[0], &r, &e))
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
