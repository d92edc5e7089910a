# scene tests: the scene spec reader (post/scene.c) and `gonio process --scene` through the
# real binary on a synthetic goniod capture (tests/post/capture.c), the tree XML read back
# with libxml2.
set(GN_SCENE_TEST_DIR ${CMAKE_CURRENT_LIST_DIR})
gn_test(test_scene_parse SOURCES ${GN_SCENE_TEST_DIR}/test_scene_parse.c LIBS gn_post
        TIMEOUT 60 LABELS scene)
