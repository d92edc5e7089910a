# scene tests: the scene spec reader (post/scene.c) and `gonio process --scene` through the
# real binary on synthetic goniod captures (tests/post/capture.c), the tree XML read back
# with libxml2 (scene_util.h).
set(GN_SCENE_TEST_DIR ${CMAKE_CURRENT_LIST_DIR})
gn_test(test_scene_parse SOURCES ${GN_SCENE_TEST_DIR}/test_scene_parse.c LIBS gn_post
        TIMEOUT 60 LABELS scene)
# one tensor-tree build each is ~13 s on 2 cores: the window test builds two (heavy)
foreach(t process window)
  # Both build tensor trees through gonio process (the RADIANCE export's and the ttree
  # stage's): minutes under ASan, so heavy — the plain suite runs them.
  set(labels scene heavy)
  gn_test(test_scene_${t} SOURCES ${GN_SCENE_TEST_DIR}/test_scene_${t}.c
          ${CMAKE_SOURCE_DIR}/tests/post/capture.c
          LIBS gn_post gn_bsdf gn_store PkgConfig::JANSSON PkgConfig::SQLITE3 PkgConfig::LIBXML2
          TIMEOUT 600 LABELS ${labels})
  target_include_directories(test_scene_${t} PRIVATE ${GN_SCENE_TEST_DIR}
                             ${CMAKE_SOURCE_DIR}/tests/post ${CMAKE_SOURCE_DIR}/tests/cli)
  add_dependencies(test_scene_${t} gonio)
endforeach()
