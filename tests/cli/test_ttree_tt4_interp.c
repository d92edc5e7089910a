/* test_ttree_tt4_interp.c — `gonio ttree` on an anisotropic interpolant with no depth
 * options, through the real binary: the default for an interpolant is a plain 2^6 TT4 (no
 * local refinement) pruned to 3,000,000 bytes a component (cli/cmd_table.c), so the --json
 * depth read back from the written tree is 6 and the text is within the cap. The tree must
 * also represent its source: near the specular peaks at the measured incidences its values
 * (read as RADIANCE reads them, `gonio eval` of the XML) are compared with the interpolant's
 * own (`gonio eval` of the interpolant), and reflection must give the same value in both
 * argument orders. Slow (a 2^6 TT4 samples 2^24 cells): label heavy. */
#include "check.h"
#include "cli_run.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static char tmp[256];

static double eval(const char *file, double ti, double pi, double to, double po)
{
    cli_result r;
    cli_run(&r, tmp, "eval %s %.17g %.17g %.17g %.17g", file, ti, pi, to, po);
    CHECK_MSG(r.status == 0, "eval %s: %s", file, r.err);
    return r.status == 0 ? atof(r.out) : NAN;
}

int main(void)
{
    snprintf(tmp, sizeof tmp, "/tmp/gn_tt4_interp_XXXXXX");
    CHECK(mkdtemp(tmp) != NULL);
    const char *dir = GN_DATA_DIR_DEFAULT "/mountain/aniso";
    char ip[512], xml[512];
    snprintf(ip, sizeof ip, "%s/a.interp", tmp);
    snprintf(xml, sizeof xml, "%s/a.xml", tmp);
    cli_result r;
    /* normal incidence and the six 20° azimuths: a hexagonal fan of six triangles */
    cli_run(&r, tmp,
            "interp %s/r_00_000.txt %s/r_20_000.txt %s/r_20_060.txt %s/r_20_120.txt "
            "%s/r_20_180.txt %s/r_20_240.txt %s/r_20_300.txt --holdout 0 -o %s --quiet",
            dir, dir, dir, dir, dir, dir, dir, ip);
    CHECK_MSG(r.status == 0, "interp: %s", r.err);
    cli_run(&r, tmp, "ttree %s -o %s --holdout 0 --json --quiet", ip, xml);
    CHECK_MSG(r.status == 0, "ttree: %s", r.err);
    json_error_t je;
    json_t *o = json_loads(r.out, 0, &je);
    CHECK_MSG(o != NULL, "ttree --json: not JSON: %s", je.text);
    json_t *rf = json_object_get(json_object_get(o, "parts"), "rf");
    const char *kind = json_string_value(json_object_get(o, "kind"));
    CHECK_MSG(kind && strcmp(kind, "TensorTree4") == 0, "kind %s", kind ? kind : "(none)");
    json_int_t lg = json_integer_value(json_object_get(rf, "max_lg"));
    json_int_t tb = json_integer_value(json_object_get(rf, "text_bytes"));
    CHECK_MSG(lg == 6, "default TT4 of an interpolant: depth 2^%lld, want 2^6", (long long)lg);
    CHECK_MSG(tb > 100000 && tb <= 3000000, "rf text %lld bytes, want ≤ 3,000,000", (long long)tb);
    json_decref(o);

    /* Peak pairs (and 3° off) at 0.7° from the measured 20° incidences: a direction on an
     * axis of the file's frame (pab-opto φ + 90°) lies on a Shirley–Chiu cell boundary, where
     * which cell a lookup falls in depends on the order (as in RADIANCE). */
    double se = 0, ss = 0, gap = 0;
    int n = 0;
    for (int pi = 0; pi < 360; pi += 60)
        for (int dt = -3; dt <= 3; dt += 3)
            for (int dp = -4; dp <= 4; dp += 4) {
                double p = pi + 0.7;
                double y = eval(ip, 20, p, 20 + dt, p + 180 + dp);
                double v = eval(xml, 20, p + 90, 20 + dt, p + 270 + dp);
                double w = eval(xml, 20 + dt, p + 270 + dp, 20, p + 90);
                se += (v - y) * (v - y);
                ss += y * y;
                gap = fmax(gap, fabs(v - w));
                n++;
            }
    double e = sqrt(se / ss);
    printf("%d peak pairs: rel RMS of the XML against the interpolant %.3f; order gap %g\n", n, e,
           gap);
    CHECK_MSG(e < 0.25, "the default TT4 misses the interpolant's peaks: rel RMS %.3f", e);
    CHECK_MSG(gap == 0, "TT4 reflection not reciprocal: gap %g", gap);

    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_ttree_tt4_interp");
}
