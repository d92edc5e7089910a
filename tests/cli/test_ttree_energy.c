/* test_ttree_energy.c — `gonio ttree`'s energy checks through the binary: for a Walter fit
 * that is Lambertian on both sides (ksr = kst = 0), R(θi) = kd and T(θi) = kdt exactly at
 * every incidence (∫ (k/π) cos θ dω = k, by hand), so with kd = kdt = 0.7 every incidence
 * of the albedo list must be in "energy_gain" and stderr must warn once, naming them;
 * with 0.45 each (R + T = 0.9) the list must be empty and stderr silent. "albedo_off" (the
 * file's R or T more than 2 % from the source's where the source's is ≥ 0.01) must be empty
 * for both (the tree of a constant is exact), and for a narrow-lobed fit squeezed into a few
 * kB (cells spanning wide incident intervals, R(θi) rising toward grazing) it must hold
 * exactly the (θi, part) pairs of the albedo list that differ so — checked against the
 * list's own numbers, some listed and some not — with one note on stderr counting them. */
#include "check.h"
#include "cli_run.h"

#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-ttree-energy-XXXXXX";
static cli_result r;

static void write_fit(const char *path, double k)
{
    FILE *f = fopen(path, "w");
    if (!f)
        exit(1);
    fprintf(f,
            "{\"fit\":\"walter\",\"model\":\"walter\",\"variant\":\"physical\",\"metric\":\"log\","
            "\"parameters\":{\"kd\":%g,\"ksr\":0,\"f0r\":0.04,\"alpha_r\":0.1,\"kst\":0,"
            "\"f0t\":0.04,\"alpha_t\":0.1,\"eta_i\":1,\"eta_o\":1.5,\"kdt\":%g}}\n",
            k, k);
    fclose(f);
}

/* "albedo_off" of o against its "albedo" list: the pairs listed are exactly those whose
 * source value is ≥ 0.01 and whose xml differs from it by more than 2 %; returns how many. */
static size_t check_off(json_t *o, const char *what)
{
    json_t *alb = json_object_get(o, "albedo"), *off = json_object_get(o, "albedo_off");
    CHECK_MSG(json_is_array(off), "%s: no albedo_off list", what);
    if (!json_is_array(off) || !json_is_array(alb))
        return 0;
    size_t want = 0, i;
    json_t *a;
    json_array_foreach(alb, i, a)
    {
        double th = json_real_value(json_object_get(a, "theta_i"));
        static const char *const part[2] = {"R", "T"};
        for (int p = 0; p < 2; p++) {
            char ks[16], kx[16];
            snprintf(ks, sizeof ks, "%s_source", part[p]);
            snprintf(kx, sizeof kx, "%s_xml", part[p]);
            double src = json_real_value(json_object_get(a, ks));
            double x = json_real_value(json_object_get(a, kx));
            int off_expected = src >= 0.01 && fabs(x / src - 1) > 0.02;
            int listed = 0;
            size_t j;
            json_t *b;
            json_array_foreach(off, j, b)
            {
                if (json_real_value(json_object_get(b, "theta_i")) != th ||
                    strcmp(json_string_value(json_object_get(b, "part")), part[p]))
                    continue;
                listed++;
                CHECK_NEAR(json_real_value(json_object_get(b, "rel")), x / src - 1, 1e-4, 1e-6);
            }
            CHECK_MSG(listed == off_expected, "%s: θi %g %s (source %.5f xml %.5f) listed %d", what,
                      th, part[p], src, x, listed);
            want += (size_t)off_expected;
        }
    }
    CHECK_MSG(json_array_size(off) == want, "%s: %zu listed, %zu expected", what,
              json_array_size(off), want);
    return want;
}

/* One run on a Lambertian fit of albedo k per side: the albedo list must read k on both
 * sides (the tree of a constant is exact up to its 4 digits and the quadrature), and
 * energy_gain must hold every entry or none. */
static void one(double k, int gain)
{
    char fit[512];
    snprintf(fit, sizeof fit, "%s/lam.json", tmp);
    write_fit(fit, k);
    cli_run(&r, tmp, "ttree %s -o %s/lam.xml --json", fit, tmp);
    CHECK_MSG(r.status == 0, "k %g: exit %d (%s)", k, r.status, r.err);
    json_t *o = json_loads(r.out, 0, NULL);
    CHECK_MSG(o != NULL, "k %g: --json output is not JSON", k);
    if (!o)
        return;
    json_t *alb = json_object_get(o, "albedo"), *g = json_object_get(o, "energy_gain");
    CHECK(json_is_array(alb) && json_array_size(alb) == 8);
    CHECK(json_is_array(g));
    size_t i;
    json_t *a;
    json_array_foreach(alb, i, a)
    {
        double R = json_real_value(json_object_get(a, "R_xml"));
        double T = json_real_value(json_object_get(a, "T_xml"));
        CHECK_MSG(fabs(R - k) < 2e-3 * k && fabs(T - k) < 2e-3 * k, "k %g θi %g: R %.5f T %.5f", k,
                  json_real_value(json_object_get(a, "theta_i")), R, T);
    }
    CHECK_MSG(check_off(o, "lambert") == 0, "k %g: albedo_off not empty", k);
    CHECK_MSG(json_array_size(g) == (gain ? json_array_size(alb) : 0),
              "k %g: %zu of %zu incidences listed", k, json_array_size(g), json_array_size(alb));
    if (gain) {
        CHECK_MSG(
            strstr(r.err, "gains energy at θi 0, 15, 30, 45, 60, 75, 85, 89°: R + T up to 1.400") !=
                NULL,
            "k %g: stderr '%s'", k, r.err);
        CHECK(strchr(r.err, '\n') == r.err + strlen(r.err) - 1); /* one line */
    } else {
        CHECK_MSG(r.err[0] == 0, "k %g: stderr '%s'", k, r.err);
    }
    json_decref(o);
}

/* walter-iso's parameters in a tree of a few kB: its R(θi) at 15–60° reads the mean of an
 * incident cell reaching grazing, its T(85°) stays within 2 % */
static void squeezed(void)
{
    char fit[512];
    snprintf(fit, sizeof fit, "%s/spec.json", tmp);
    FILE *f = fopen(fit, "w");
    if (!f)
        exit(1);
    fprintf(f, "{\"fit\":\"walter\",\"model\":\"walter\",\"variant\":\"physical\","
               "\"metric\":\"log\",\"parameters\":{\"kd\":0.02,\"ksr\":0.9,\"f0r\":0.04,"
               "\"alpha_r\":0.08,\"kst\":0.85,\"f0t\":0.04,\"alpha_t\":0.15,\"eta_i\":1,"
               "\"eta_o\":1.5,\"kdt\":0}}\n");
    fclose(f);
    cli_run(&r, tmp, "ttree %s -o %s/spec.xml --max-bytes 3000 --json", fit, tmp);
    CHECK_MSG(r.status == 0, "squeezed: exit %d (%s)", r.status, r.err);
    json_t *o = json_loads(r.out, 0, NULL);
    CHECK_MSG(o != NULL, "squeezed: --json output is not JSON");
    if (!o)
        return;
    size_t n = check_off(o, "squeezed");
    size_t total = 2 * json_array_size(json_object_get(o, "albedo"));
    CHECK_MSG(n >= 4 && n < total, "squeezed: %zu of %zu pairs off", n, total);
    char want[128];
    snprintf(want, sizeof want, "by more than 2 %% at %zu of the listed incidences", n);
    CHECK_MSG(strstr(r.err, want) != NULL, "squeezed: stderr '%s'", r.err);
    const char *note = strstr(r.err, "note:");
    CHECK(note && !strstr(note + 1, "note:")); /* one note */
    json_decref(o);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    one(0.7, 1);
    one(0.45, 0);
    squeezed();
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        return 1;
    return check_done("test_ttree_energy");
}
