/* cmd_eval.c — `gonio eval REPR θi φi θo φo` and `gonio eval REPR -`: evaluate a
 * representation at one direction pair, or at every "θi φi θo φo" line of stdin, printing
 * the BSDF in sr⁻¹ one value per line with round-trip precision. REPR is a Walter fit written
 * by `gonio fit walter --out` or an interpolant written by `gonio interp -o` (angles in
 * pab-opto degrees, θ > 90: back side), or an LBNL/RADIANCE BSDF XML file (tensor tree or
 * Klems; recognised by a first non-blank '<'; post/repr.c tells the kinds apart), whose angles are
 * in the file's own frame: (θ, φ) → (sin θ cos φ, sin θ sin φ, cos θ), both directions pointing
 * away from the surface, and the value is the one RADIANCE's bsdfquery prints for the vector pair
 * "i o" (gn_bxml_eval). */
#include "cli.h"
#include "post.h"

#include <ctype.h>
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

static const char *const angle_name[4] = {"theta_i", "phi_i", "theta_o", "phi_o"};

/* Angle k (theta_i, phi_i, theta_o, phi_o) from the text s: theta in 0..180, phi finite.
 * 0 ok; −1 with the reason, naming the angle and the text, in msg. */
static int angle(const char *s, int k, double *v, char *msg, size_t n)
{
    double x = 0;
    int theta = k % 2 == 0;
    if (cli_strict_num(s, &x))
        snprintf(msg, n, "%s '%s' is not a number", angle_name[k], s);
    else if (theta && !(x >= 0 && x <= 180))
        snprintf(msg, n, "%s %s is outside 0..180", angle_name[k], s);
    else if (!isfinite(x))
        snprintf(msg, n, "%s %s is not finite", angle_name[k], s);
    else {
        *v = x;
        return 0;
    }
    return -1;
}

/* The four angles of one stdin line (already stripped of its newline); 0 ok, −1 with
 * the reason in msg. */
static int parse_line(char *p, double a[4], char *msg, size_t n)
{
    char *tok[5];
    int nt = 0;
    for (char *t = strtok(p, " \t\r"); t && nt < 5; t = strtok(NULL, " \t\r"))
        tok[nt++] = t;
    if (nt != 4) {
        snprintf(msg, n, "expected 4 angles \"theta_i phi_i theta_o phi_o\", found %s%d",
                 nt > 4 ? "more than " : "", nt > 4 ? 4 : nt);
        return -1;
    }
    for (int k = 0; k < 4; k++)
        if (angle(tok[k], k, &a[k], msg, n))
            return -1;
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
    char msg[256];
    if (npos == 5)
        for (int k = 0; k < 4; k++)
            if (angle(pos[1 + k], k, &a[k], msg, sizeof msg))
                return cli_usage("eval", usage_text, msg);
    gn_err e;
    gn_err_clear(&e);
    gn_repr r;
    if (cli_readable(pos[0], &e) || gn_repr_open(pos[0], &r, &e))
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
        size_t len = strlen(line);
        int whole = len > 0 && line[len - 1] == '\n';
        ln++;
        if (!whole && !feof(stdin)) {
            if (len + 1 < sizeof line)
                gn_err_set(&e, GN_EFORMAT, "stdin:%ld: a NUL byte in the line", ln);
            else
                gn_err_set(&e, GN_EFORMAT, "stdin:%ld: line longer than %zu bytes", ln,
                           sizeof line - 2);
            repr_free(&r);
            return cli_fail("eval", &e);
        }
        char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '\n' || *p == '\r' || *p == '\0' || *p == '#')
            continue;
        p[strcspn(p, "\n")] = 0;
        double v[4];
        if (parse_line(p, v, msg, sizeof msg)) {
            gn_err_set(&e, GN_EFORMAT, "stdin:%ld: %s", ln, msg);
            repr_free(&r);
            return cli_fail("eval", &e);
        }
        printf("%s\n", gn_fmt_double(buf, sizeof buf, value(&r, v[0], v[1], v[2], v[3])));
    }
    repr_free(&r);
    return fflush(stdout) == 0 ? CLI_OK : CLI_FAIL;
}
