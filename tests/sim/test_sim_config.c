/* test_sim_config.c — gn_sim_config_load: a good file over the defaults (every section,
 * zone across the azimuth wrap, faults, [sample] keys to the callback), and bad files
 * whose errors name path:line — unknown key, non-number, unknown (even empty) section,
 * bad fault kind, unknown axis, value out of range, missing fault kind, noise_floor of
 * the wrong length, [sample] with no taker, a syntax error — leaving the config as it was. */
#include "simtest.h"

#include <stdlib.h>
#include <unistd.h>

static char dir[512];

static const char *write_file(const char *name, const char *text)
{
    static char path[600];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f) {
        perror(path);
        exit(1);
    }
    fputs(text, f);
    fclose(f);
    return path;
}

typedef struct sample_keys {
    int n;
    double albedo;
} sample_keys;

static int sample_kv(void *ctx, const char *key, const char *value, gn_err *e)
{
    sample_keys *s = ctx;
    if (strcmp(key, "albedo") != 0)
        return gn_err_set(e, GN_ENOTFOUND, "no such sample key");
    s->albedo = strtod(value, NULL);
    s->n++;
    return 0;
}

static void good(void)
{
    const char *p = write_file("good.ini", "; a comment\n"
                                           "[sim]\n"
                                           "seed = 0x2a\n"
                                           "shutter_time = 0.5\n"
                                           "\n"
                                           "[axis.det_axis1]\n"
                                           "  vmax = 150   ; indented keys are keys\n"
                                           "amax = 1500\n"
                                           "[axis.sample_theta]\n"
                                           "settle = 3\n"
                                           "[lamp]\n"
                                           "warmup_tau = 120\n"
                                           "drift_per_h = 0.001\n"
                                           "[detector]\n"
                                           "full_scale = 100, 10, 1\n"
                                           "dark_offset = -1e-5\n"
                                           "[reach]\n"
                                           "shadow_cone = 7\n"
                                           "[zone.source_optics]\n"
                                           "az_lo = 350\n"
                                           "az_hi = 10\n"
                                           "el_lo = -12\n"
                                           "el_hi = 12\n"
                                           "[zone.camera]\n"
                                           "az_lo = 100\n"
                                           "az_hi = 110\n"
                                           "[fault.1]\n"
                                           "kind = stall\n"
                                           "device = det_axis1\n"
                                           "at = 120\n"
                                           "[fault.x]\n"
                                           "kind = timeout\n"
                                           "device = monitor\n"
                                           "prob = 0.25\n"
                                           "once = 0\n"
                                           "[sample]\n"
                                           "albedo = 0.8\n");
    gn_sim_config c;
    gn_sim_config_default(&c);
    sample_keys sk = {0, 0};
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_sim_config_load(&c, p, sample_kv, &sk, &e) == 0);
    CHECK_MSG(e.code == 0, "%s", e.msg);
    CHECK(c.seed == 42 && c.model.shutter_time == 0.5);
    CHECK(c.model.axis[GN_AX_DET1].vmax == 150 && c.model.axis[GN_AX_DET1].amax == 1500);
    CHECK(c.model.axis[GN_AX_DET2].vmax == 200); /* untouched default */
    CHECK(c.model.axis[GN_AX_SAMPLE_THETA].settle == 3);
    CHECK(c.model.lamp.warmup_tau == 120 && c.lamp.drift_per_h == 0.001 && c.lamp.noise == 0.001);
    CHECK(c.model.det.ngains == 3 && c.model.det.full_scale[2] == 1);
    CHECK_NEAR(c.det.noise_floor[0], 1e-2, 1e-12, 0); /* follows the new ranges */
    CHECK(c.det.dark_offset == -1e-5 && c.model.reach.shadow_cone == 7);
    CHECK(c.model.reach.nzones == 3);
    int so = 0;
    for (int k = 0; k < c.model.reach.nzones; k++) {
        const gn_zone *z = &c.model.reach.zones[k];
        if (strcmp(z->name, "source_optics") == 0) {
            so++;
            CHECK((z->az_lo == 350 && z->az_hi == 360) || (z->az_lo == 0 && z->az_hi == 10));
            CHECK(z->el_lo == -12 && z->el_hi == 12);
        } else {
            CHECK(strcmp(z->name, "camera") == 0 && z->az_lo == 100 && z->el_lo == -90);
        }
    }
    CHECK(so == 2);
    CHECK(c.nfaults == 2);
    CHECK(c.faults[0].kind == GN_FAULT_STALL && strcmp(c.faults[0].device, "det_axis1") == 0);
    CHECK(c.faults[0].at == 120 && c.faults[0].prob == 1 && c.faults[0].once == 1);
    CHECK(c.faults[1].kind == GN_FAULT_TIMEOUT && c.faults[1].prob == 0.25 &&
          c.faults[1].once == 0);
    CHECK(sk.n == 1 && sk.albedo == 0.8);
    /* the loaded config makes a world */
    gn_clock *clk = gn_clock_virtual_new(0);
    gn_sim_world *w;
    CHECK(gn_sim_world_new(&w, &c, clk, &e) == 0);
    gn_sim_world_free(w);
    gn_clock_free(clk);
}

/* A bad file: loading fails, the message starts with path:line and contains want. */
static void bad(const char *name, const char *text, int line, const char *want)
{
    const char *p = write_file(name, text);
    gn_sim_config c, before;
    gn_sim_config_default(&c);
    before = c;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_sim_config_load(&c, p, NULL, NULL, &e) != 0, "%s loaded", name);
    char head[700];
    snprintf(head, sizeof head, "%s:%d: ", p, line);
    CHECK_MSG(strncmp(e.msg, head, strlen(head)) == 0 && contains(e.msg, want),
              "%s: got \"%s\", want \"%s...%s\"", name, e.msg, head, want);
    CHECK(memcmp(&c, &before, sizeof c) == 0);
}

int main(void)
{
    snprintf(dir, sizeof dir, "%s/sim-config-XXXXXX", GN_BINARY_DIR);
    if (!mkdtemp(dir)) {
        perror(dir);
        return 1;
    }
    good();
    bad("key.ini", "[lamp]\nwarmup_tau = 10\n\nwarmup = 3\n", 4, "unknown key 'warmup' in [lamp]");
    bad("num.ini", "[axis.det_axis2]\nvmax = fast\n", 2, "vmax = 'fast': expected a number");
    bad("num2.ini", "[sim]\nshutter_time = 0.2s\n", 2, "expected a number");
    bad("sect.ini", "[sim]\nseed = 3\n[lamps]\n", 3, "unknown section [lamps]");
    bad("kind.ini", "[fault.1]\ndevice = det\nkind = explode\n", 3,
        "kind = 'explode': not a fault kind");
    bad("axis.ini", "\n[axis.det_axis3]\nvmax = 1\n", 2, "unknown axis [axis.det_axis3]");
    bad("range.ini", "[lamp]\nwarm_band = 2\n", 2, "warm_band = 2: outside (0, 1)");
    bad("nokind.ini", "[sim]\n[fault.a]\ndevice = det\nat = 5\n", 2, "[fault.a]: needs kind");
    bad("nf.ini", "[detector]\nnoise_floor = 1e-4, 1e-5\n", 2, "noise_floor has 2 values for 6");
    bad("sample.ini", "[sample]\nalbedo = 0.3\n", 2, "no sample model takes options");
    bad("syntax.ini", "[sim]\nseed = 1\nthis line has no equals sign\n", 3, "syntax error");
    bad("outside.ini", "seed = 1\n", 1, "outside any section");
    bad("seed.ini", "[sim]\nseed = -4\n", 2, "expected an unsigned integer");
    bad("zone.ini", "[zone.lamp_post]\nel_lo = 1\n", 1, "needs az_lo and az_hi");
    gn_sim_config c;
    gn_sim_config_default(&c);
    gn_err e;
    gn_err_clear(&e);
    char missing[600];
    snprintf(missing, sizeof missing, "%s/none.ini", dir);
    CHECK(gn_sim_config_load(&c, missing, NULL, NULL, &e) == GN_EIO);
    CHECK(contains(e.msg, "none.ini: cannot open"));
    /* cleanup */
    static const char *const names[] = {"good",   "key",    "num",     "num2",   "sect",
                                        "kind",   "axis",   "range",   "nokind", "nf",
                                        "sample", "syntax", "outside", "seed",   "zone"};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
        char p[600];
        snprintf(p, sizeof p, "%s/%s.ini", dir, names[k]);
        unlink(p);
    }
    rmdir(dir);
    return check_done("test_sim_config");
}
