/* test_scene_parse.c — the scene spec reader (post/scene.c): every field of a spec written
 * by hand here is read back as written; every kind of error (bad type, unknown key,
 * duplicate key, empty or repeated lists, unknown names, budget out of (0, 1], missing
 * fields, not an object, bad JSON) fails with the exact "file: $.path: ..." message a user
 * sees; the example scenes in etc/scenes/ parse; and the run check (gn_scene_check) names
 * the first component a run lacks and refuses XYZ saying what the run measured (Y only);
 * max_tree_bytes is an optional integer in [10000, 1e9]. */
#include "check.h"
#include "post.h"

#include <string.h>

static gn_scene sc;
static gn_err e;

static int parse(const char *text)
{
    gn_err_clear(&e);
    return gn_scene_parse("s.json", text, strlen(text), &sc, &e);
}

/* The text fails and its message starts with want. */
#define BAD(text, want)                                                                            \
    do {                                                                                           \
        int rc_ = parse(text);                                                                     \
        CHECK_MSG(rc_ == GN_EFORMAT && strncmp(e.msg, want, strlen(want)) == 0,                    \
                  "rc %d: got \"%s\", want \"%s...\"", rc_, e.msg, want);                          \
    } while (0)

#define OK_BODY "\"colour\":\"Y\",\"error_budget\":0.1"

int main(void)
{
    /* every field */
    CHECK(parse("{\"name\":\"window\",\"comment\":\"a glazing\","
                "\"components\":[\"t_back\",\"r_front\"],\"colour\":\"Y\",\"error_budget\":0.25,"
                "\"renderers\":[\"gltf\",\"radiance\",\"pbrt\"]}") == 0);
    CHECK(strcmp(sc.name, "window") == 0 && strcmp(sc.comment, "a glazing") == 0);
    CHECK(strcmp(sc.file, "s.json") == 0);
    /* bits by gn_part: rf 0, rb 1, tf 2, tb 3 */
    CHECK(sc.components == ((1u << 0) | (1u << 3)));
    CHECK(sc.component_index[3] == 0 && sc.component_index[0] == 1);
    CHECK(sc.component_index[1] == -1 && sc.component_index[2] == -1);
    CHECK(sc.colour == GN_SCENE_Y);
    CHECK(sc.error_budget == 0.25);
    /* bits by gn_export_target: radiance 0, mitsuba 1, pbrt 2, gltf 3 */
    CHECK(sc.renderers == ((1u << 0) | (1u << 2) | (1u << 3)));
    CHECK(parse("{\"components\":[\"r_back\",\"t_front\",\"r_front\",\"t_back\"],\"colour\":"
                "\"XYZ\",\"error_budget\":1,\"renderers\":[\"mitsuba\"]}") == 0);
    CHECK(sc.components == 0xFu && sc.colour == GN_SCENE_XYZ && sc.error_budget == 1);
    CHECK(sc.renderers == (1u << 1) && sc.name[0] == 0 && sc.comment[0] == 0);
    CHECK(strcmp(gn_scene_component_name(GN_PART_TF), "t_front") == 0);
    CHECK(strcmp(gn_scene_component_name(GN_PART_RB), "r_back") == 0);

    /* unknown key, duplicate key (top level and nested) */
    BAD("{\"components\":[\"r_front\"]," OK_BODY ",\"renderers\":[\"pbrt\"],\"colours\":1}",
        "s.json: $.colours: unknown key");
    BAD("{\"components\":[\"r_front\"]," OK_BODY ",\"renderers\":[\"pbrt\"],\"colour\":\"Y\"}",
        "s.json: $.colour: duplicate key (line 1");
    BAD("{\"components\":{\"a\":1,\"a\":2}," OK_BODY ",\"renderers\":[\"pbrt\"]}",
        "s.json: $: duplicate key \"a\" in a nested object");
    /* bad types */
    BAD("{\"components\":\"r_front\"," OK_BODY ",\"renderers\":[\"pbrt\"]}",
        "s.json: $.components: expected an array of components");
    BAD("{\"components\":[\"r_front\",3]," OK_BODY ",\"renderers\":[\"pbrt\"]}",
        "s.json: $.components[1]: expected a string");
    BAD("{\"components\":[\"r_front\"],\"colour\":1,\"error_budget\":0.1,\"renderers\":[\"pbrt\"]}",
        "s.json: $.colour: expected a string");
    BAD("{\"components\":[\"r_front\"],\"colour\":\"Y\",\"error_budget\":\"0.1\","
        "\"renderers\":[\"pbrt\"]}",
        "s.json: $.error_budget: expected a number");
    BAD("{\"components\":[\"r_front\"]," OK_BODY ",\"renderers\":\"pbrt\"}",
        "s.json: $.renderers: expected an array of renderers");
    BAD("{\"name\":7,\"components\":[\"r_front\"]," OK_BODY ",\"renderers\":[\"pbrt\"]}",
        "s.json: $.name: expected a string");
    BAD("{\"comment\":[],\"components\":[\"r_front\"]," OK_BODY ",\"renderers\":[\"pbrt\"]}",
        "s.json: $.comment: expected a string");
    /* empty and repeated lists, unknown names */
    BAD("{\"components\":[]," OK_BODY ",\"renderers\":[\"pbrt\"]}",
        "s.json: $.components: expected at least one component");
    BAD("{\"components\":[\"r_front\"]," OK_BODY ",\"renderers\":[]}",
        "s.json: $.renderers: expected at least one renderer");
    BAD("{\"components\":[\"t_front\",\"r_front\",\"t_front\"]," OK_BODY
        ",\"renderers\":[\"pbrt\"]}",
        "s.json: $.components[2]: t_front listed twice (first at $.components[0])");
    BAD("{\"components\":[\"r_front\",\"tf\"]," OK_BODY ",\"renderers\":[\"pbrt\"]}",
        "s.json: $.components[1]: expected one of r_front, r_back, t_front, t_back, found \"tf\"");
    BAD("{\"components\":[\"r_front\"]," OK_BODY ",\"renderers\":[\"pbrt\",\"blender\"]}",
        "s.json: $.renderers[1]: expected one of radiance, mitsuba, pbrt, gltf, found \"blender\"");
    BAD("{\"components\":[\"r_front\"]," OK_BODY ",\"renderers\":[\"gltf\",\"gltf\"]}",
        "s.json: $.renderers[1]: gltf listed twice");
    BAD("{\"components\":[\"r_front\"],\"colour\":\"RGB\",\"error_budget\":0.1,"
        "\"renderers\":[\"pbrt\"]}",
        "s.json: $.colour: expected \"Y\" or \"XYZ\", found \"RGB\"");
    /* the budget: (0, 1] */
    BAD("{\"components\":[\"r_front\"],\"colour\":\"Y\",\"error_budget\":0,\"renderers\":[\"pbrt\"]"
        "}",
        "s.json: $.error_budget: expected a number in (0, 1], found 0");
    BAD("{\"components\":[\"r_front\"],\"colour\":\"Y\",\"error_budget\":-0.1,"
        "\"renderers\":[\"pbrt\"]}",
        "s.json: $.error_budget: expected a number in (0, 1], found -0.1");
    BAD("{\"components\":[\"r_front\"],\"colour\":\"Y\",\"error_budget\":1.5,"
        "\"renderers\":[\"pbrt\"]}",
        "s.json: $.error_budget: expected a number in (0, 1], found 1.5");
    /* missing fields */
    BAD("{\"colour\":\"Y\",\"error_budget\":0.1,\"renderers\":[\"pbrt\"]}",
        "s.json: $.components: required list of components missing");
    BAD("{\"components\":[\"r_front\"],\"error_budget\":0.1,\"renderers\":[\"pbrt\"]}",
        "s.json: $.colour: required string missing");
    BAD("{\"components\":[\"r_front\"],\"colour\":\"Y\",\"renderers\":[\"pbrt\"]}",
        "s.json: $.error_budget: required number missing");
    BAD("{\"components\":[\"r_front\"]," OK_BODY "}",
        "s.json: $.renderers: required list of renderers missing");
    /* not an object; not JSON (line:column) */
    BAD("[1,2]", "s.json: $: expected a JSON object");
    BAD("{\"components\":[\"r_front\"],", "s.json:1:");

    /* the example scenes of etc/scenes */
    gn_err_clear(&e);
    CHECK_MSG(gn_scene_load(GN_SOURCE_DIR "/etc/scenes/window.json", &sc, &e) == 0, "%s", e.msg);
    CHECK(sc.components == ((1u << 0) | (1u << 2)) && sc.colour == GN_SCENE_Y);
    CHECK(sc.error_budget == 0.1 && sc.renderers == ((1u << 0) | (1u << 3)));
    gn_err_clear(&e);
    CHECK_MSG(gn_scene_load(GN_SOURCE_DIR "/etc/scenes/reflector.json", &sc, &e) == 0, "%s", e.msg);
    CHECK(sc.components == 1u && sc.renderers == ((1u << 1) | (1u << 2)));
    gn_err_clear(&e);
    CHECK(gn_scene_load(GN_BINARY_DIR "/no/such/scene.json", &sc, &e) == GN_ENOTFOUND);
    CHECK(strstr(e.msg, "no/such/scene.json: cannot open") != NULL);

    /* the run check: the first listed component the run lacks */
    CHECK(parse("{\"components\":[\"r_front\",\"t_front\"]," OK_BODY
                ",\"renderers\":[\"pbrt\"]}") == 0);
    gn_err_clear(&e);
    CHECK(gn_scene_check(&sc, 1u << GN_PART_RF | 1u << GN_PART_TF, 3, &e) == 0);
    CHECK(gn_scene_check(&sc, 0xFu, 3, &e) == 0);
    CHECK(gn_scene_check(&sc, 1u << GN_PART_RF, 3, &e) == GN_EINVAL);
    CHECK_MSG(strcmp(e.msg, "s.json: $.components[1]: t_front: run 3 measured no transmission") ==
                  0,
              "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_scene_check(&sc, 1u << GN_PART_RF | 1u << GN_PART_TB, 3, &e) == GN_EINVAL);
    CHECK_MSG(strcmp(e.msg, "s.json: $.components[1]: t_front: run 3 measured no transmission "
                            "with light on the front side") == 0,
              "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_scene_check(&sc, 1u << GN_PART_TF, 12, &e) == GN_EINVAL);
    CHECK_MSG(strcmp(e.msg, "s.json: $.components[0]: r_front: run 12 measured no reflection") == 0,
              "%s", e.msg);
    CHECK(parse("{\"components\":[\"r_front\"],\"colour\":\"XYZ\",\"error_budget\":0.1,"
                "\"renderers\":[\"pbrt\"]}") == 0);
    gn_err_clear(&e);
    CHECK(gn_scene_check(&sc, 0xFu, 3, &e) == GN_EINVAL);
    CHECK_MSG(strcmp(e.msg, "s.json: $.colour: XYZ: run 3 measured luminance (Y) only (one "
                            "channel per stream; use \"Y\")") == 0,
              "%s", e.msg);
    /* a run with 3-channel streams: still refused, saying the normalised data is Y */
    gn_err_clear(&e);
    CHECK(gn_scene_check(&sc, 0xFu | GN_SCENE_MEASURED_3CH, 7, &e) == GN_EINVAL);
    CHECK_MSG(strncmp(e.msg, "s.json: $.colour: XYZ: run 7 has 3-channel streams, but its "
                             "normalised BSDF is luminance (Y) only", 96) == 0,
              "%s", e.msg);
    /* the colour is checked before the components */
    gn_err_clear(&e);
    CHECK(gn_scene_check(&sc, 1u << GN_PART_TF, 3, &e) == GN_EINVAL);
    CHECK(strstr(e.msg, "$.colour") != NULL);

    /* max_tree_bytes: optional integer in [10000, 1e9] */
    CHECK(parse("{\"components\":[\"r_front\"]," OK_BODY ",\"renderers\":[\"radiance\"]}") == 0);
    CHECK(sc.max_tree_bytes == 0);
    CHECK(parse("{\"components\":[\"r_front\"]," OK_BODY
                ",\"renderers\":[\"radiance\"],\"max_tree_bytes\":123456}") == 0);
    CHECK(sc.max_tree_bytes == 123456);
    BAD("{\"components\":[\"r_front\"]," OK_BODY
        ",\"renderers\":[\"radiance\"],\"max_tree_bytes\":9999}",
        "s.json: $.max_tree_bytes: expected an integer from 10000 to 1000000000, found 9999");
    BAD("{\"components\":[\"r_front\"]," OK_BODY
        ",\"renderers\":[\"radiance\"],\"max_tree_bytes\":2e5}",
        "s.json: $.max_tree_bytes: expected an integer (bytes per tree component");
    BAD("{\"components\":[\"r_front\"]," OK_BODY
        ",\"renderers\":[\"radiance\"],\"max_tree_bytes\":\"1M\"}",
        "s.json: $.max_tree_bytes: expected an integer");
    return check_done("test_scene_parse");
}
