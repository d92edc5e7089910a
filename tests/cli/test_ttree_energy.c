/* test_ttree_energy.c — `gonio ttree`'s energy check through the binary: for a Walter fit
 * that is Lambertian on both sides (ksr = kst = 0), R(θi) = kd and T(θi) = kdt exactly at
 * every incidence (∫ (k/π) cos θ dω = k, by hand), so with kd = kdt = 0.7 every incidence
 * of the albedo list must be in "energy_gain" and stderr must warn once, naming them;
 * with 0.45 each (R + T = 0.9) the list must be empty and stderr silent. */
#include "check.h"
#include "cli_run.h"

#include <jansson.h>
#include <math.h>
#include <stdlib.h>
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

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    one(0.7, 1);
    one(0.45, 0);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        return 1;
    return check_done("test_ttree_energy");
}
