/* test_sim_xml.c — an LBNL/RADIANCE XML BSDF as the simulated sample ([sample] xml = PATH):
 * a hand-written TT4 file whose reflection block ("Reflection Back", RADIANCE's rf) is the
 * constant 0.3 and whose transmission block ("Transmission Back", tf) is 0.05 gives exactly
 * those values for light from the front, through both sample callbacks; a file without a
 * transmission block transmits nothing; the sample's description names the file; a missing
 * or malformed file is one error naming it; the config loader takes the key. */
#include "check.h"
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static void write_xml(const char *path, int with_t)
{
    FILE *f = fopen(path, "w");
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<WindowElement xmlns=\"http://windows.lbl.gov\">\n"
               "<WindowElementType>System</WindowElementType>\n<FileType>BSDF</FileType>\n"
               "<Optical><Layer>\n<Material><Name>const</Name></Material>\n"
               "<DataDefinition><IncidentDataStructure>TensorTree4</IncidentDataStructure>"
               "</DataDefinition>\n");
    const char *dirs[2] = {"Reflection Back", "Transmission Back"};
    const char *vals[2] = {"0.3", "0.05"};
    for (int k = 0; k < 1 + with_t; k++)
        fprintf(f, "<WavelengthData><LayerNumber>System</LayerNumber>"
                   "<Wavelength unit=\"Integral\">Visible</Wavelength>\n<WavelengthDataBlock>"
                   "<WavelengthDataDirection>%s</WavelengthDataDirection>\n"
                   "<AngleBasis>LBNL/Shirley-Chiu</AngleBasis>"
                   "<ScatteringDataType>BTDF</ScatteringDataType>\n"
                   "<ScatteringData>{ %s }</ScatteringData>\n</WavelengthDataBlock></WavelengthData>\n",
                dirs[k], vals[k]);
    fprintf(f, "</Layer></Optical>\n</WindowElement>\n");
    fclose(f);
}

static void values(const char *path, int with_t)
{
    gn_err e;
    gn_err_clear(&e);
    gn_sim_sample *s = gn_sim_sample_new();
    CHECK(gn_sim_sample_kv(s, "xml", path, &e) == 0);
    CHECK_MSG(gn_sim_sample_ready(s, &e) == 0, "%s", e.msg);
    CHECK(gn_sim_sample_transmits(s) == with_t);
    char d[4200];
    gn_sim_sample_describe(s, d, sizeof d);
    CHECK(strstr(d, path) != NULL);
    for (int k = 0; k < 50; k++) {
        gn_angles a = {5 + k, 7.0 * k, 3 + 1.5 * k, 360.0 - 5 * k};
        CHECK_NEAR(gn_sim_sample_bsdf(s, &a), 0.3, 1e-6, 0);
        a.theta_o = 180 - a.theta_o;
        CHECK_NEAR(gn_sim_sample_bsdf(s, &a), with_t ? 0.05 : 0.0, 1e-6, 0);
        double i[3] = {sin(0.01 * k), 0, cos(0.01 * k)}, o[3] = {0, sin(0.02 * k), cos(0.02 * k)};
        CHECK_NEAR(gn_sim_sample_bsdf_vec(s, i, o), 0.3, 1e-6, 0);
    }
    gn_sim_sample_free(s);
}

int main(void)
{
    char dir[] = "/tmp/gn_sim_xml_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char a[256], b[256], bad[256], ini[256];
    snprintf(a, sizeof a, "%s/rt.xml", dir);
    snprintf(b, sizeof b, "%s/r.xml", dir);
    snprintf(bad, sizeof bad, "%s/bad.xml", dir);
    write_xml(a, 1);
    write_xml(b, 0);
    values(a, 1);
    values(b, 0);

    gn_err e;
    gn_err_clear(&e);
    gn_sim_sample *s = gn_sim_sample_new();
    FILE *f = fopen(bad, "w");
    fprintf(f, "junk\n<?xml version=\"1.0\"?><WindowElement/>\n");
    fclose(f);
    CHECK(gn_sim_sample_kv(s, "xml", bad, &e) == 0);
    CHECK(gn_sim_sample_ready(s, &e) != 0);
    CHECK_MSG(strstr(e.msg, "bad.xml") != NULL, "%s", e.msg);
    CHECK(gn_sim_sample_kv(s, "xml", "", &e) == GN_EINVAL);
    gn_sim_sample_free(s);

    /* through the config loader, as goniod and gonio sim read it */
    snprintf(ini, sizeof ini, "%s/sim.ini", dir);
    f = fopen(ini, "w");
    fprintf(f, "[sample]\nxml = %s\n", a);
    fclose(f);
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    gn_err_clear(&e);
    s = gn_sim_sample_new();
    int rc = gn_sim_config_load(&cfg, ini, gn_sim_sample_kv, s, &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    CHECK(gn_sim_sample_ready(s, &e) == 0);
    gn_angles g = {30, 0, 30, 180};
    CHECK_NEAR(gn_sim_sample_bsdf(s, &g), 0.3, 1e-6, 0);
    gn_sim_sample_free(s);
    unlink(a), unlink(b), unlink(bad), unlink(ini), rmdir(dir);
    return check_done("test_sim_xml");
}
