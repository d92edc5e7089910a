/* cmd_eval.c — `gonio eval REPR θi φi θo φo` and `gonio eval REPR -`: evaluate a fitted
 * representation (today: a Walter fit written by `gonio fit walter --out`) at one direction
 * pair, or at every "θi φi θo φo" line of stdin, printing the BSDF in sr⁻¹ one value per
 * line with round-trip precision. Angles are pab-opto degrees (θ > 90: back side). */
#include "cli.h"
#include "fit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage_text[] =
    "usage: gonio eval FIT.json THETA_I PHI_I THETA_O PHI_O\n"
    "       gonio eval FIT.json -      (lines \"THETA_I PHI_I THETA_O PHI_O\" on stdin)\n"
    "  Print the BSDF value (1/sr) of a fitted representation at each direction pair;\n"
    "  angles in degrees, pab-opto convention (theta 0-180, > 90 is the back side).\n";

static int angle(const char *s, double lo, double hi, double *v)
{
    char *end;
    double x = strtod(s, &end);
    if (end == s || *end || !(x >= lo && x <= hi))
        return -1;
    *v = x;
    return 0;
}

static double value(const gn_walter *m, double ti, double pi, double to, double po)
{
    double i[3], o[3];
    gn_dir_from_pab(ti, pi, i);
    gn_dir_from_pab(to, po, o);
    return gn_walter_value(m, i, o);
}

int cmd_eval(int argc, char **argv)
{
    const char *pos[8];
    int npos = 0;
    int rc = cli_parse(argc, argv, 2, NULL, 0, pos, 8, &npos, usage_text);
    if (rc)
        return rc;
    if (npos != 2 && npos != 5)
        return cli_usage("eval", usage_text, "expected FIT.json and four angles, or FIT.json -");
    if (npos == 2 && strcmp(pos[1], "-") != 0)
        return cli_usage("eval", usage_text, "expected four angles or '-'");
    double a[4];
    if (npos == 5)
        for (int k = 0; k < 4; k++)
            if (angle(pos[1 + k], k % 2 ? -1e6 : 0, k % 2 ? 1e6 : 180, &a[k]))
                return cli_usage("eval", usage_text, "angles: theta in 0..180, phi finite");
    gn_err e;
    gn_err_clear(&e);
    gn_walter m;
    if (gn_fit_json_load(pos[0], &m, NULL, &e))
        return cli_fail("eval", &e);
    char buf[64];
    if (npos == 5) {
        printf("%s\n", gn_fmt_double(buf, sizeof buf, value(&m, a[0], a[1], a[2], a[3])));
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
            return cli_fail("eval", &e);
        }
        printf("%s\n", gn_fmt_double(buf, sizeof buf, value(&m, ti, pi, to, po)));
    }
    return fflush(stdout) == 0 ? CLI_OK : CLI_FAIL;
}
