/* test_table_cli.c — `gonio interp`, `gonio ttree`, `gonio klems` and `gonio eval` on their
 * files, through the real binary on the generated walter-iso set (both hemispheres, light
 * from the front only): usage errors exit 2, failures exit 1 with one line naming the
 * problem; the interpolant, tree and Klems files evaluate close to the exact model (the
 * long-double reference of tests/bsdf/bsdf_ref.h, independent of the code under test);
 * the XML holds exactly the measured components (RADIANCE's rf and tf, written "Reflection
 * Back" and "Transmission Back") and no others; the --json figures match the files. */
#include "bsdf_ref.h"
#include "check.h"
#include "cli_run.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char tmp[256], set[1024], files[16384];
static const gn_walter_params TRUTH = {GN_MODEL_WALTER, 0.02, 0.9, 0.04, 0.08, 0.08, 0.08,
                                       0.85, 0.04, 0.15, 1.0, 1.5, 0.0};

static double truth(double ti, double pi, double to, double po)
{
    double i[3], o[3];
    gn_dir_from_pab(ti, pi, i);
    gn_dir_from_pab(to, po, o);
    return (double)ref_f(&TRUTH, i, o);
}

static double eval(const char *repr, double ti, double pi, double to, double po)
{
    cli_result r;
    cli_run(&r, tmp, "eval %s %g %g %g %g", repr, ti, pi, to, po);
    CHECK_MSG(r.status == 0, "eval %s: %s", repr, r.err);
    return r.status == 0 ? atof(r.out) : NAN;
}

static long long fsize(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0 ? (long long)sb.st_size : -1;
}

/* One line on stderr containing want, and the exit code. */
static void fails(int code, const char *want, const char *args)
{
    cli_result r;
    cli_run(&r, tmp, "%s", args);
    CHECK_MSG(r.status == code, "gonio %s: exit %d, want %d (%s)", args, r.status, code, r.err);
    CHECK_MSG(strstr(r.err, want) != NULL, "gonio %s: stderr '%s' lacks '%s'", args, r.err, want);
    if (code == 1)
        CHECK_MSG(strchr(r.err, '\n') == r.err + strlen(r.err) - 1, "not one line: %s", r.err);
}

static json_t *run_json(const char *args)
{
    cli_result r;
    cli_run(&r, tmp, "%s --json --quiet", args);
    CHECK_MSG(r.status == 0, "gonio %s: %s", args, r.err);
    json_error_t je;
    json_t *o = json_loads(r.out, 0, &je);
    CHECK_MSG(o != NULL, "gonio %s: not JSON: %s", args, je.text);
    return o;
}

static double jpath(json_t *o, const char *a, const char *b, const char *c, const char *d)
{
    json_t *v = json_object_get(o, a);
    if (b)
        v = json_object_get(v, b);
    if (c)
        v = json_object_get(v, c);
    if (d)
        v = json_object_get(v, d);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

static void usage_errors(void)
{
    fails(2, "no input", "interp -o x.interp");
    fails(2, "-o INTERP is required", files);
    char a[20000];
    snprintf(a, sizeof a, "interp %s -o %s/x --symmetry diagonal", files + 7, tmp);
    fails(2, "--symmetry", a);
    fails(2, "out of range", "ttree a.interp -o a.xml --rank 5");
    fails(2, "--parts", "ttree a.interp -o a.xml --parts rf,zz");
    fails(2, "gonio ttree options", "klems a.interp -o a.xml --res 5");
    fails(2, "gonio klems options", "ttree a.interp -o a.xml --samples 5");
    fails(2, "unknown option", "ttree a.interp -x 3");
}

static void failures(void)
{
    char args[4096], junk[512];
    snprintf(args, sizeof args, "interp %s/none_r_00.txt -o %s/n.interp", tmp, tmp);
    fails(1, "none_r_00.txt", args);
    snprintf(junk, sizeof junk, "%s/junk.bin", tmp);
    FILE *f = fopen(junk, "wb");
    fwrite("\x01\x02\x03garbage", 1, 10, f);
    fclose(f);
    snprintf(args, sizeof args, "ttree %s -o %s/j.xml", junk, tmp);
    fails(1, "junk.bin", args);
    snprintf(args, sizeof args, "eval %s 0 0 0 0", junk);
    fails(1, "junk.bin", args);
    snprintf(junk, sizeof junk, "%s/notfit.json", tmp);
    f = fopen(junk, "w");
    fputs("{\"hello\": 1}\n", f);
    fclose(f);
    snprintf(args, sizeof args, "klems %s -o %s/j.xml", junk, tmp);
    fails(1, "not a fit", args);
}

int main(void)
{
    snprintf(tmp, sizeof tmp, "/tmp/gn_table_cli_XXXXXX");
    CHECK(mkdtemp(tmp) != NULL);
    snprintf(set, sizeof set, "%s/mountain/walter-iso", check_data_dir());
    int n = snprintf(files, sizeof files, "interp");
    for (int k = 0; k < 6; k++)
        n += snprintf(files + n, sizeof files - (size_t)n, " %s/r_%02d_000.txt %s/t_%02d_000.txt",
                      set, 15 * k, set, 15 * k);
    usage_errors();
    failures();

    /* the interpolant */
    char args[20000], ip[512], tt[512], kl[512];
    snprintf(ip, sizeof ip, "%s/w.interp", tmp);
    snprintf(args, sizeof args, "%s -o %s --truth %s/truth.txt", files, ip, set);
    json_t *o = run_json(args);
    CHECK(jpath(o, "lobes", NULL, NULL, NULL) > 6);
    CHECK(jpath(o, "bytes", NULL, NULL, NULL) == (double)fsize(ip));
    CHECK(strcmp(json_string_value(json_object_get(o, "symmetry")), "isotropic") == 0);
    double r_ho = jpath(o, "errors", "reflection", "held_out_samples", "rel_rms");
    double t_tr = jpath(o, "errors", "transmission", "truth", "rel_rms");
    CHECK_MSG(r_ho < 0.15, "interp held-out R rel-RMS %g", r_ho);
    CHECK_MSG(t_tr < 0.15, "interp truth T rel-RMS %g", t_tr);
    json_decref(o);
    /* values: at the specular peak, off-peak, at the refracted peak (sin θt = sin 45°/1.5),
     * at an unmeasured θi */
    static const double q[][4] = {{30, 0, 30, 180}, {30, 0, 50, 120}, {45, 0, 151.87, 180},
                                  {22.5, 0, 22.5, 180}, {52, 40, 35, 250}};
    for (size_t k = 0; k < sizeof q / sizeof q[0]; k++) {
        double y = truth(q[k][0], q[k][1], q[k][2], q[k][3]);
        double v = eval(ip, q[k][0], q[k][1], q[k][2], q[k][3]);
        CHECK_MSG(fabs(v - y) <= 0.2 * y + 2e-3, "interp at %g %g %g %g: %g, truth %g", q[k][0],
                  q[k][1], q[k][2], q[k][3], v, y);
    }

    /* the tree from the interpolant: TT3 with rf and tf only */
    snprintf(tt, sizeof tt, "%s/w.xml", tmp);
    snprintf(args, sizeof args, "ttree %s -o %s", ip, tt);
    o = run_json(args);
    CHECK(strcmp(json_string_value(json_object_get(o, "kind")), "TensorTree3") == 0);
    CHECK(jpath(o, "bytes", NULL, NULL, NULL) == (double)fsize(tt));
    json_t *parts = json_object_get(o, "parts");
    CHECK(json_object_get(parts, "rf") && json_object_get(parts, "tf"));
    CHECK(!json_object_get(parts, "rb") && !json_object_get(parts, "tb"));
    json_decref(o);
    char grep[4096];
    snprintf(grep, sizeof grep,
             "grep -c 'Reflection Back\\|Transmission Back' %s | grep -qx 2 && "
             "! grep -q 'Reflection Front\\|Transmission Front' %s", tt, tt);
    CHECK(system(grep) == 0);
    /* XML angles are in the file's frame: pab-opto φ + 90° */
    for (size_t k = 0; k < sizeof q / sizeof q[0]; k++) {
        double y = truth(q[k][0], q[k][1], q[k][2], q[k][3]);
        double v = eval(tt, q[k][0], q[k][1] + 90, q[k][2], q[k][3] + 90);
        CHECK_MSG(fabs(v - y) <= 0.3 * y + 3e-3, "tree at %g %g %g %g: %g, truth %g", q[k][0],
                  q[k][1], q[k][2], q[k][3], v, y);
        if (q[k][2] < 90) { /* reflection: the renderer's argument order */
            double w = eval(tt, q[k][2], q[k][3] + 90, q[k][0], q[k][1] + 90);
            CHECK_MSG(fabs(w - y) <= 0.3 * y + 3e-3, "tree reversed at %g %g %g %g: %g, truth %g",
                      q[k][0], q[k][1], q[k][2], q[k][3], w, y);
        }
    }
    fails(1, "none of the requested components",
          (snprintf(args, sizeof args, "ttree %s -o %s/x.xml --parts rb,tb", ip, tmp), args));

    /* Klems from the interpolant; smooth directions only (patches are ~10–15° wide) */
    snprintf(kl, sizeof kl, "%s/k.xml", tmp);
    snprintf(args, sizeof args, "klems %s -o %s --samples 16", ip, kl);
    o = run_json(args);
    CHECK(strcmp(json_string_value(json_object_get(o, "kind")), "klems") == 0);
    CHECK(jpath(o, "bytes", NULL, NULL, NULL) == (double)fsize(kl));
    json_decref(o);
    snprintf(grep, sizeof grep, "grep -q 'LBNL/Klems Full' %s && ! grep -q 'Reflection Front' %s",
             kl, kl);
    CHECK(system(grep) == 0);
    double y = truth(20, 0, 60, 90), v = eval(kl, 20, 90, 60, 180);
    CHECK_MSG(fabs(v - y) <= 0.5 * y + 2e-3, "klems off-peak %g, truth %g", v, y);

    snprintf(args, sizeof args, "rm -rf %s", tmp);
    CHECK(system(args) == 0);
    return check_done("test_table_cli");
}
