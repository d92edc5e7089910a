/* test_ttree_deep_cli.c — `gonio ttree --deep K` through the real binary: a TT4 of an
 * anisotropic Walter fit (a narrow GGX lobe, αx 0.05, αy 0.2) on a 2^3 grid, without and with
 * local refinement to 2^5. The refined tree must reach depth 5 (the --json "max_lg", read
 * back from the written tree), be more accurate near the specular peaks against the
 * long-double reference of tests/bsdf/bsdf_ref.h (independent of the builder and the
 * reader), and stay reciprocal (TT4 reflection: both argument orders give the same value);
 * --deep values that cannot mean anything are usage errors (exit 2). A size-capped TT4
 * keeps 2 significant digits by default (--digits): every number in its tree text has at
 * most 2, and --digits 3 gives 3. */
#include "bsdf_ref.h"
#include "check.h"
#include "cli_run.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static char tmp[256];
static const gn_walter_params TRUTH = {.model = GN_MODEL_ANISO,
                                       .kd = 0.02,
                                       .ksr = 0.9,
                                       .f0r = 0.04,
                                       .alpha_r = 0.08,
                                       .alpha_rx = 0.05,
                                       .alpha_ry = 0.2,
                                       .kst = 0.85,
                                       .f0t = 0.04,
                                       .alpha_t = 0.15,
                                       .eta_i = 1,
                                       .eta_o = 1.5,
                                       .kdt = 0};

/* The reference in pab-opto angles (the fit's frame). */
static double truth(double ti, double pi, double to, double po)
{
    double i[3], o[3];
    gn_dir_from_pab(ti, pi, i);
    gn_dir_from_pab(to, po, o);
    return (double)ref_f(&TRUTH, i, o);
}

static double eval(const char *xml, double ti, double pi, double to, double po)
{
    cli_result r;
    cli_run(&r, tmp, "eval %s %.17g %.17g %.17g %.17g", xml, ti, pi, to, po);
    CHECK_MSG(r.status == 0, "eval %s: %s", xml, r.err);
    return r.status == 0 ? atof(r.out) : NAN;
}

static void usage(const char *args, const char *want)
{
    cli_result r;
    cli_run(&r, tmp, "%s", args);
    CHECK_MSG(r.status == 2, "gonio %s: exit %d, want 2 (%s)", args, r.status, r.err);
    CHECK_MSG(strstr(r.err, want) != NULL, "gonio %s: stderr '%s' lacks '%s'", args, r.err, want);
}

/* Build a tree; returns the depth the --json figures give for rf (−1 on failure). */
static int build(const char *fit, const char *xml, int deep)
{
    cli_result r;
    cli_run(&r, tmp, "ttree %s -o %s --parts rf --res 3 --deep %d --tolerance 0.1 --json --quiet",
            fit, xml, deep);
    CHECK_MSG(r.status == 0, "ttree --deep %d: %s", deep, r.err);
    json_error_t je;
    json_t *o = json_loads(r.out, 0, &je);
    CHECK_MSG(o != NULL, "ttree --json: not JSON: %s", je.text);
    json_t *lg = json_object_get(json_object_get(json_object_get(o, "parts"), "rf"), "max_lg");
    int d = json_is_integer(lg) ? (int)json_integer_value(lg) : -1;
    CHECK(strcmp(json_string_value(json_object_get(o, "kind")), "TensorTree4") == 0);
    json_decref(o);
    return d;
}

/* The largest count of significant digits among the numbers of xml's tree text (between
 * <ScatteringData> and </ScatteringData>); −1 when there is none. */
static int max_digits(const char *xml)
{
    FILE *f = fopen(xml, "r");
    CHECK(f != NULL);
    if (!f)
        return -1;
    static char buf[1 << 22];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    char *p = strstr(buf, "<ScatteringData>"), *end = p ? strstr(p, "</ScatteringData>") : NULL;
    if (!p || !end)
        return -1;
    int worst = -1;
    for (p += 16; p < end;) {
        if (!((*p >= '0' && *p <= '9') || *p == '.')) {
            p++;
            continue;
        }
        int d = 0, lead = 1; /* digits of the mantissa, leading zeros not counted */
        for (; p < end && ((*p >= '0' && *p <= '9') || *p == '.'); p++)
            if (*p >= '1' && *p <= '9')
                d++, lead = 0;
            else if (*p == '0' && !lead)
                d++;
        if (p < end && (*p == 'e' || *p == 'E')) /* the exponent is not the mantissa's */
            for (p++; p < end && (*p == '-' || *p == '+' || (*p >= '0' && *p <= '9')); p++)
                ;
        if (d > worst)
            worst = d;
    }
    return worst;
}

/* A 2^3 TT4 of rf capped at 20 kB with option opt set to val (val NULL: the default), and
 * the number the --json figures give for rf under key (−1 when missing). */
static double capped_key(const char *fit, const char *xml, const char *opt, const char *val,
                         const char *key)
{
    cli_result r;
    cli_run(&r, tmp,
            "ttree %s -o %s --parts rf --res 3 --deep 0 --max-bytes 20000 %s%s%s --json "
            "--quiet --holdout 0",
            fit, xml, val ? opt : "", val ? " " : "", val ? val : "");
    CHECK_MSG(r.status == 0, "ttree %s: %s", opt, r.err);
    json_t *o = json_loads(r.out, 0, NULL);
    json_t *d = json_object_get(json_object_get(json_object_get(o, "parts"), "rf"), key);
    double v = json_is_number(d) ? json_number_value(d) : -1;
    json_decref(o);
    return v;
}

/* The "digits" of such a tree with --digits as given. */
static int capped(const char *fit, const char *xml, const char *digits)
{
    return (int)capped_key(fit, xml, "--digits", digits, "digits");
}

/* Its "log_weight" with --log-weight as given. */
static double log_weight(const char *fit, const char *xml, const char *w)
{
    return capped_key(fit, xml, "--log-weight", w, "log_weight");
}

int main(void)
{
    snprintf(tmp, sizeof tmp, "/tmp/gn_deep_cli_XXXXXX");
    CHECK(mkdtemp(tmp) != NULL);
    char fit[512], a[512], b[512], args[2048];
    snprintf(fit, sizeof fit, "%s/aniso.json", tmp);
    FILE *f = fopen(fit, "w");
    CHECK(f != NULL);
    fprintf(f,
            "{\"model\": \"aniso\", \"parameters\": {\"kd\": %.17g, \"ksr\": %.17g, "
            "\"f0r\": %.17g, \"alpha_r\": %.17g, \"alpha_rx\": %.17g, \"alpha_ry\": %.17g, "
            "\"kst\": %.17g, \"f0t\": %.17g, \"alpha_t\": %.17g, \"eta_i\": %.17g, "
            "\"eta_o\": %.17g, \"kdt\": %.17g}}\n",
            TRUTH.kd, TRUTH.ksr, TRUTH.f0r, TRUTH.alpha_r, TRUTH.alpha_rx, TRUTH.alpha_ry,
            TRUTH.kst, TRUTH.f0t, TRUTH.alpha_t, TRUTH.eta_i, TRUTH.eta_o, TRUTH.kdt);
    fclose(f);

    snprintf(args, sizeof args, "ttree %s -o %s/x.xml --deep 5.5", fit, tmp);
    usage(args, "--deep 5.5: not a whole number");
    snprintf(args, sizeof args, "ttree %s -o %s/x.xml --deep 13", fit, tmp);
    usage(args, "out of range");
    snprintf(args, sizeof args, "ttree %s -o %s/x.xml --res 5 --deep 4", fit, tmp);
    usage(args, "--deep");
    snprintf(args, sizeof args, "klems %s -o %s/x.xml --deep 6", fit, tmp);
    usage(args, "gonio ttree options");
    snprintf(args, sizeof args, "ttree %s -o %s/x.xml --digits 5", fit, tmp);
    usage(args, "out of range");
    snprintf(args, sizeof args, "ttree %s -o %s/x.xml --digits 2.5", fit, tmp);
    usage(args, "--digits 2.5: not a whole number");
    snprintf(args, sizeof args, "klems %s -o %s/x.xml --digits 3", fit, tmp);
    usage(args, "gonio ttree options");
    snprintf(args, sizeof args, "ttree %s -o %s/x.xml --log-weight -0.5", fit, tmp);
    usage(args, "out of range");
    snprintf(args, sizeof args, "ttree %s -o %s/x.xml --log-weight 11", fit, tmp);
    usage(args, "out of range");
    snprintf(args, sizeof args, "klems %s -o %s/x.xml --log-weight 0", fit, tmp);
    usage(args, "gonio ttree options");
    {
        char lw[512];
        snprintf(lw, sizeof lw, "%s/lw.xml", tmp);
        CHECK_MSG(log_weight(fit, lw, NULL) == 0.05, "default log weight is not 0.05");
        CHECK_MSG(log_weight(fit, lw, "0") == 0, "--log-weight 0 not taken");
        CHECK_MSG(log_weight(fit, lw, "0.25") == 0.25, "--log-weight 0.25 not taken");
    }

    char c2[512], c3[512];
    snprintf(c2, sizeof c2, "%s/capped2.xml", tmp);
    snprintf(c3, sizeof c3, "%s/capped3.xml", tmp);
    CHECK_MSG(capped(fit, c2, NULL) == 2, "a capped TT4 does not default to 2 digits");
    CHECK_MSG(capped(fit, c3, "3") == 3, "--digits 3 not taken");
    int d2 = max_digits(c2), d3 = max_digits(c3);
    CHECK_MSG(d2 == 2, "default capped TT4: numbers with up to %d digits, want 2", d2);
    CHECK_MSG(d3 == 3, "--digits 3: numbers with up to %d digits, want 3", d3);

    snprintf(a, sizeof a, "%s/flat.xml", tmp);
    snprintf(b, sizeof b, "%s/deep.xml", tmp);
    CHECK_MSG(build(fit, a, 0) == 3, "--deep 0: the tree is not 2^3 deep");
    CHECK_MSG(build(fit, b, 5) == 5, "--deep 5: the tree is not refined to 2^5");

    /* Near the specular peak (and 3° off it in θ) at four θi × three φi. XML angles are in
     * the file's frame: pab-opto φ + 90°. */
    double ea = 0, eb = 0, ss = 0, gap = 0;
    int n = 0;
    for (int ti = 20; ti <= 65; ti += 15)
        for (int pi = 0; pi <= 90; pi += 45)
            for (int dt = -3; dt <= 3; dt += 3) {
                double y = truth(ti, pi, ti + dt, pi + 180);
                double va = eval(a, ti, pi + 90, ti + dt, pi + 270);
                double vb = eval(b, ti, pi + 90, ti + dt, pi + 270);
                double vr = eval(b, ti + dt, pi + 270, ti, pi + 90);
                ea += (va - y) * (va - y);
                eb += (vb - y) * (vb - y);
                ss += y * y;
                gap = fmax(gap, fabs(vb - vr));
                n++;
            }
    ea = sqrt(ea / ss);
    eb = sqrt(eb / ss);
    printf("peak pairs %d: rel RMS 2^3 %.3f, refined to 2^5 %.3f; largest order gap %g\n", n, ea,
           eb, gap);
    CHECK_MSG(eb < 0.6 * ea, "refinement did not help: %.3f against %.3f", eb, ea);
    CHECK_MSG(eb < 0.4, "refined tree: rel RMS %.3f at the peaks", eb);
    CHECK_MSG(gap == 0, "TT4 reflection not reciprocal: gap %g", gap);

    snprintf(args, sizeof args, "rm -rf %s", tmp);
    CHECK(system(args) == 0);
    return check_done("test_ttree_deep_cli");
}
