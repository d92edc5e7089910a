/* test_scene_window.c — the example scene etc/scenes/window.json (r_front, t_front, Y,
 * budget 0.1, radiance + gltf) through `gonio process --scene` on a synthetic capture
 * that measured reflection and transmission (scene_util.h): the tree XML, parsed with
 * libxml2, holds exactly the two blocks by their hand-written RADIANCE names ("Reflection
 * Back", "Transmission Back"), TT3; the tree records the scene's budget and components;
 * the exports are RADIANCE's and glTF's only. The same components listed in another order
 * with another name and comment change nothing (the stages depend on the set, not the
 * text); a budget change reruns the tree and the exports (the RADIANCE export's own tree
 * is built to the scene's budget: its metrics.tree records it), nothing else. The
 * RADIANCE export holds the scene's two components too (libxml2: the same two blocks). */
#include "scene_util.h"

int main(void)
{
    const char *tmp = GN_BINARY_DIR "/test_scene_window.d";
    mkdir(tmp, 0777);
    char db[512], args[2048], out[600], xdir[700], xml[700], scene[600], rmcmd[700];
    snprintf(db, sizeof db, "%s/cap.db", tmp);
    gn_walter m;
    long long run = scene_capture(db, 1, &m);
    snprintf(out, sizeof out, "%s/out", tmp);
    snprintf(xdir, sizeof xdir, "%s/export", out);
    snprintf(xml, sizeof xml, "%s/bsdf.xml", out);
    snprintf(rmcmd, sizeof rmcmd, "rm -rf '%s'", out);
    CHECK(system(rmcmd) == 0);

    snprintf(args, sizeof args, "%lld --db %s --out %s --scene %s/etc/scenes/window.json", run, db,
             out, GN_SOURCE_DIR);
    json_t *o = process(tmp, args);
    CHECK(o != NULL);
    CHECK(strcmp(status_of(o, "ttree"), "ran") == 0);
    xml_facts f = read_xml(xml);
    CHECK(f.ok && f.blocks == 2 && f.tt3 == 1 && f.tt4 == 0);
    int rb = strcmp(f.dirs[0], "Reflection Back") == 0 || strcmp(f.dirs[1], "Reflection Back") == 0;
    int tb =
        strcmp(f.dirs[0], "Transmission Back") == 0 || strcmp(f.dirs[1], "Transmission Back") == 0;
    CHECK_MSG(rb && tb, "%s / %s", f.dirs[0], f.dirs[1]);
    json_t *tm = json_array_get(json_object_get(stage_of(o, "ttree"), "metrics"), 0);
    CHECK(json_number_value(json_object_get(tm, "error_budget")) == 0.1);
    json_t *comps = json_object_get(tm, "components");
    CHECK(json_array_size(comps) == 2);
    CHECK(strcmp(json_string_value(json_array_get(comps, 0)), "rf") == 0);
    CHECK(strcmp(json_string_value(json_array_get(comps, 1)), "tf") == 0);
    long long bytes1 = json_integer_value(json_object_get(tm, "bytes"));
    CHECK(exists(xdir, "walter.cal") && exists(xdir, "walter.rad") &&
          exists(xdir, "walter.gltf"));
    CHECK(!exists(xdir, "walter.pbrt") && !exists(xdir, "walter.mitsuba.xml"));
    /* normalise, fit, two exports, interp, ttree */
    CHECK(rows(db, run, NULL) == 6);
    json_decref(o);

    /* the same scene in other words */
    snprintf(scene, sizeof scene, "%s/scene.json", tmp);
    write_file(scene, "{\"name\":\"other\",\"comment\":\"same needs\",\"components\":[\"t_front\","
                      "\"r_front\"],\"colour\":\"Y\",\"error_budget\":0.1,"
                      "\"max_tree_bytes\":1000000,\"renderers\":[\"gltf\",\"radiance\"]}");
    snprintf(args, sizeof args, "%lld --db %s --out %s --scene %s", run, db, out, scene);
    o = process(tmp, args);
    CHECK(o != NULL);
    const char *st[] = {"normalise", "fit", "export", "interp", "ttree"};
    for (int k = 0; k < 5; k++)
        CHECK_MSG(strcmp(status_of(o, st[k]), "unchanged") == 0, "%s", st[k]);
    CHECK(json_integer_value(json_object_get(o, "artifacts_added")) == 0);
    CHECK(json_integer_value(json_object_get(o, "artifacts_removed")) == 0);
    json_decref(o);

    /* a looser budget: the trees (ttree stage, RADIANCE export), no larger than before */
    write_file(scene, "{\"components\":[\"t_front\",\"r_front\"],\"colour\":\"Y\","
                      "\"error_budget\":0.3,\"renderers\":[\"gltf\",\"radiance\"]}");
    o = process(tmp, args);
    CHECK(o != NULL);
    for (int k = 0; k < 5; k++)
        CHECK_MSG(strcmp(status_of(o, st[k]), k == 4 || k == 2 ? "ran" : "unchanged") == 0, "%s",
                  st[k]);
    size_t xk;
    json_t *x;
    json_array_foreach(json_object_get(stage_of(o, "export"), "metrics"), xk, x)
    {
        const char *tg = json_string_value(json_object_get(x, "target"));
        json_t *tr = json_object_get(x, "tree");
        CHECK(tg && (strcmp(tg, "radiance") == 0) == (tr != NULL));
        if (tr)
            CHECK(json_number_value(json_object_get(tr, "budget")) == 0.3);
    }
    char rx[800];
    snprintf(rx, sizeof rx, "%s/walter.radiance.xml", xdir);
    xml_facts fx = read_xml(rx);
    CHECK(fx.ok && fx.blocks == 2);
    /* one reflection and one transmission block (which transmission block serves t_front
     * is export/'s business, checked by reading values back in test_export_parts) */
    CHECK_MSG(fx.blocks == 2 && ((strncmp(fx.dirs[0], "Reflection", 10) == 0 &&
                                  strncmp(fx.dirs[1], "Transmission", 12) == 0) ||
                                 (strncmp(fx.dirs[1], "Reflection", 10) == 0 &&
                                  strncmp(fx.dirs[0], "Transmission", 12) == 0)),
              "%s / %s", fx.dirs[0], fx.dirs[1]);
    tm = json_array_get(json_object_get(stage_of(o, "ttree"), "metrics"), 0);
    CHECK(json_number_value(json_object_get(tm, "error_budget")) == 0.3);
    long long bytes2 = json_integer_value(json_object_get(tm, "bytes"));
    CHECK_MSG(bytes2 > 0 && bytes2 <= bytes1, "%lld > %lld", bytes2, bytes1);
    CHECK(read_xml(xml).blocks == 2);
    CHECK(rows(db, run, "ttree") == 1 && rows(db, run, NULL) == 6);
    json_decref(o);

    cap_remove(db);
    return check_done("test_scene_window");
}
