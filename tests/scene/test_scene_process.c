/* test_scene_process.c — `gonio process RUN --db DB --scene SCENE.json` through the real
 * binary on synthetic goniod captures (scene_util.h). Independent references: the tree XML
 * is parsed with libxml2 and its WavelengthData blocks counted and named by hand
 * (RADIANCE's reversed naming: r_front is "Reflection Back"); artifact rows are counted
 * with SQL; files are looked for on disk.
 *   1. r_front + radiance on a run that measured R and T: the XML has one block, the
 *      reflection, TT3 (isotropic); only the radiance export is written.
 *   2. the same plus pbrt: only the export stage reruns (the tree's inputs are unchanged);
 *      the earlier export row goes.
 *   3. gltf only: no interp and no ttree stage; their rows and files, and the radiance and
 *      pbrt exports', are removed; three rows remain (normalise, fit, gltf).
 *   4. a reflection-only run and a scene asking for t_front: fails before any work naming
 *      $.components[1], writes no row, no normalised stream and no output directory; XYZ
 *      ("run N measured luminance (Y) only": the capture's streams have one channel) and a
 *      bad budget are refused likewise; a reflection scene on it works.
 * In 1 the RADIANCE export follows the scene too: its .rad has 3 real arguments (front
 * reflectance only, read by hand), its tree one reflection block (libxml2), and the export
 * row's metrics.tree states the budget (the scene's) met or missed, within the scene's
 * max_tree_bytes. */
#include "scene_util.h"

int main(void)
{
    const char *tmp = GN_BINARY_DIR "/test_scene_process.d";
    mkdir(tmp, 0777);
    char db[512], db2[512], args[2048], out[600], xdir[700], xml[700], scene[600], rmcmd[700];
    snprintf(db, sizeof db, "%s/cap.db", tmp);
    snprintf(db2, sizeof db2, "%s/refl.db", tmp);
    gn_walter m;
    long long run = scene_capture(db, 1, &m);
    snprintf(out, sizeof out, "%s/out", tmp);
    snprintf(xdir, sizeof xdir, "%s/export", out);
    snprintf(xml, sizeof xml, "%s/bsdf.xml", out);
    snprintf(scene, sizeof scene, "%s/scene.json", tmp);
    snprintf(rmcmd, sizeof rmcmd, "rm -rf '%s'", out);
    CHECK(system(rmcmd) == 0);

    /* 1. reflection only, for RADIANCE */
    /* budget 0.3: the trees (the ttree stage's and the export's) meet it in a few seconds;
     * a tighter one costs the ttree stage half a minute and checks nothing more here */
    write_file(scene, "{\"components\":[\"r_front\"],\"colour\":\"Y\",\"error_budget\":0.3,"
                      "\"renderers\":[\"radiance\"],\"max_tree_bytes\":60000}");
    snprintf(args, sizeof args, "%lld --db %s --out %s --scene %s", run, db, out, scene);
    json_t *o = process(tmp, args);
    CHECK(o != NULL);
    const char *st[] = {"normalise", "fit", "export", "interp", "ttree"};
    for (int k = 0; k < 5; k++)
        CHECK_MSG(strcmp(status_of(o, st[k]), "ran") == 0, "%s", st[k]);
    xml_facts f = read_xml(xml);
    CHECK(f.ok && f.blocks == 1 && f.tt3 == 1 && f.tt4 == 0);
    CHECK_MSG(strcmp(f.dirs[0], "Reflection Back") == 0, "%s", f.dirs[0]);
    CHECK(exists(xdir, "walter.cal") && exists(xdir, "walter.rad") && exists(xdir, "walter.radiance.xml"));
    CHECK(!exists(xdir, "walter.pbrt") && !exists(xdir, "walter.gltf"));
    /* normalise, fit, one export (radiance), interp, ttree */
    CHECK(rows(db, run, NULL) == 5);
    CHECK(rows(db, run, "export") == 1);
    json_t *tm = json_array_get(json_object_get(stage_of(o, "ttree"), "metrics"), 0);
    CHECK(json_number_value(json_object_get(tm, "error_budget")) == 0.3);
    CHECK(json_array_size(json_object_get(tm, "components")) == 1);
    /* the RADIANCE export of the fit: front reflection only, the scene's budget and cap */
    char rx[800];
    snprintf(rx, sizeof rx, "%s/walter.radiance.xml", xdir);
    xml_facts fx = read_xml(rx);
    CHECK(fx.ok && fx.blocks == 1 && strcmp(fx.dirs[0], "Reflection Back") == 0);
    snprintf(rx, sizeof rx, "%s/walter.rad", xdir);
    FILE *rf = fopen(rx, "r");
    char line[512];
    int nreal = -1, nline = 0;
    while (rf && fgets(line, sizeof line, rf))
        if (line[0] != '#' && ++nline == 4)
            nreal = atoi(line);
    if (rf)
        fclose(rf);
    CHECK_MSG(nreal == 3, "walter.rad: %d real arguments", nreal);
    json_t *em = json_array_get(json_object_get(stage_of(o, "export"), "metrics"), 0);
    json_t *tree = json_object_get(em, "tree");
    CHECK(json_number_value(json_object_get(tree, "budget")) == 0.3);
    CHECK(json_integer_value(json_object_get(tree, "cap")) == 60000);
    CHECK(json_integer_value(json_object_get(tree, "bytes")) <= 60000);
    double terr = json_number_value(json_object_get(tree, "error"));
    CHECK(json_is_true(json_object_get(tree, "met")) == (terr <= 0.3));
    const char *fig = json_string_value(json_object_get(stage_of(o, "export"), "figure"));
    CHECK_MSG(fig && strstr(fig, terr <= 0.3 ? "meets budget 0.3" : "BUDGET MISSED"), "%s",
              fig ? fig : "(none)");
    json_decref(o);

    /* 2. one renderer more: the exports only */
    write_file(scene, "{\"components\":[\"r_front\"],\"colour\":\"Y\",\"error_budget\":0.3,"
                      "\"renderers\":[\"pbrt\",\"radiance\"],\"max_tree_bytes\":60000}");
    o = process(tmp, args);
    CHECK(o != NULL);
    for (int k = 0; k < 5; k++)
        CHECK_MSG(strcmp(status_of(o, st[k]), k == 2 ? "ran" : "unchanged") == 0, "%s", st[k]);
    CHECK(exists(xdir, "walter.cal") && exists(xdir, "walter.pbrt"));
    /* the earlier export row went, two new ones came */
    CHECK(json_integer_value(json_object_get(o, "artifacts_added")) == 2);
    CHECK(json_integer_value(json_object_get(o, "artifacts_removed")) == 1);
    CHECK(rows(db, run, "export") == 2 && rows(db, run, NULL) == 6);
    CHECK(read_xml(xml).blocks == 1);
    json_decref(o);

    /* 3. glTF only: no tree; what the wider scene left is removed */
    write_file(scene, "{\"components\":[\"r_front\",\"t_front\"],\"colour\":\"Y\","
                      "\"error_budget\":0.08,\"renderers\":[\"gltf\"]}");
    o = process(tmp, args);
    CHECK(o != NULL);
    CHECK(strcmp(status_of(o, "fit"), "unchanged") == 0);
    CHECK(strcmp(status_of(o, "export"), "ran") == 0);
    CHECK(strcmp(status_of(o, "interp"), "not needed") == 0);
    CHECK(strcmp(status_of(o, "ttree"), "not needed") == 0);
    CHECK(json_integer_value(json_object_get(o, "artifacts_removed")) == 4);
    CHECK(rows(db, run, "interp") == 0 && rows(db, run, "ttree") == 0);
    CHECK(rows(db, run, "export") == 1 && rows(db, run, NULL) == 3);
    CHECK(!exists(out, "bsdf.xml") && !exists(out, "interp.bin"));
    CHECK(!exists(xdir, "walter.cal") && !exists(xdir, "walter.rad") && !exists(xdir, "walter.radiance.xml"));
    CHECK(!exists(xdir, "walter.pbrt"));
    CHECK(exists(xdir, "walter.gltf") && exists(out, "fit.json"));
    json_decref(o);

    /* 4. a reflection-only run: t_front is refused before any work */
    gn_walter m2;
    long long run2 = scene_capture(db2, 0, &m2);
    char out2[600];
    snprintf(out2, sizeof out2, "%s/out2", tmp);
    snprintf(rmcmd, sizeof rmcmd, "rm -rf '%s'", out2);
    CHECK(system(rmcmd) == 0);
    write_file(scene, "{\"components\":[\"r_front\",\"t_front\"],\"colour\":\"Y\","
                      "\"error_budget\":0.1,\"renderers\":[\"radiance\",\"gltf\"]}");
    cli_run(&r, tmp, "process %lld --db %s --out %s --scene %s", run2, db2, out2, scene);
    CHECK(r.status == 1);
    char want[1024];
    snprintf(want, sizeof want,
             "gonio process: %s: $.components[1]: t_front: run %lld measured no transmission\n",
             scene, run2);
    CHECK_MSG(strcmp(r.err, want) == 0, "got \"%s\"", r.err);
    CHECK(rows(db2, run2, NULL) == 0);
    CHECK(!exists(out2, "."));
    CHECK(sql_int(db2, "SELECT count(*) FROM stream WHERE source='normalise'") == 0);
    write_file(scene, "{\"components\":[\"r_front\"],\"colour\":\"XYZ\",\"error_budget\":0.1,"
                      "\"renderers\":[\"radiance\"]}");
    cli_run(&r, tmp, "process %lld --db %s --out %s --scene %s", run2, db2, out2, scene);
    snprintf(want, sizeof want,
             "gonio process: %s: $.colour: XYZ: run %lld measured luminance (Y) only (one channel "
             "per stream; use \"Y\")\n",
             scene, run2);
    CHECK(r.status == 1);
    CHECK_MSG(strcmp(r.err, want) == 0, "got \"%s\"", r.err);
    CHECK(rows(db2, run2, NULL) == 0 && !exists(out2, "."));
    write_file(scene, "{\"components\":[\"r_front\"],\"colour\":\"Y\",\"error_budget\":2,"
                      "\"renderers\":[\"radiance\"]}");
    cli_run(&r, tmp, "process %lld --db %s --out %s --scene %s", run2, db2, out2, scene);
    snprintf(want, sizeof want,
             "gonio process: %s: $.error_budget: expected a number in (0, 1], found 2\n", scene);
    CHECK(r.status == 1);
    CHECK_MSG(strcmp(r.err, want) == 0, "got \"%s\"", r.err);
    CHECK(rows(db2, run2, NULL) == 0 && !exists(out2, "."));
    /* the reflection scene on the reflection-only run works */
    write_file(scene, "{\"components\":[\"r_front\"],\"colour\":\"Y\",\"error_budget\":0.1,"
                      "\"renderers\":[\"pbrt\"]}");
    snprintf(args, sizeof args, "%lld --db %s --out %s --scene %s", run2, db2, out2, scene);
    o = process(tmp, args);
    CHECK(o != NULL);
    CHECK(strcmp(status_of(o, "ttree"), "not needed") == 0);
    snprintf(xdir, sizeof xdir, "%s/export", out2);
    CHECK(exists(xdir, "walter.pbrt") && !exists(xdir, "walter.rad"));
    CHECK(rows(db2, run2, NULL) == 3);
    json_decref(o);

    cap_remove(db);
    cap_remove(db2);
    return check_done("test_scene_process");
}
