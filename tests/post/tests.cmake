# post module tests: the normaliser and the stage runner against synthetic captures written by the capture
# contract (capture.c), compared with the truth evaluated independently.
set(GN_POST_TEST_DIR ${CMAKE_CURRENT_LIST_DIR})
foreach(t walter range refuse idem)
  gn_test(test_norm_${t} SOURCES ${GN_POST_TEST_DIR}/test_norm_${t}.c ${GN_POST_TEST_DIR}/capture.c
          LIBS gn_post gn_fit gn_bsdf gn_store PkgConfig::SQLITE3 TIMEOUT 300 LABELS post)
  target_include_directories(test_norm_${t} PRIVATE ${GN_POST_TEST_DIR})
endforeach()
gn_test(test_norm_cli SOURCES ${GN_POST_TEST_DIR}/test_norm_cli.c ${GN_POST_TEST_DIR}/capture.c
        LIBS gn_post gn_bsdf gn_store PkgConfig::JANSSON TIMEOUT 300 LABELS post)
target_include_directories(test_norm_cli PRIVATE ${GN_POST_TEST_DIR} ${CMAKE_SOURCE_DIR}/tests/cli)
add_dependencies(test_norm_cli gonio)
# The chain on the simulator: goniod's core measures, the normaliser turns the raw capture
# into a BSDF, the fit recovers the sample (the gonio binary).
gn_test(test_norm_goniod SOURCES ${GN_POST_TEST_DIR}/test_norm_goniod.c
        LIBS gn_post gn_daemon gn_bsdf gn_store PkgConfig::JANSSON PkgConfig::SQLITE3 TIMEOUT 600
        LABELS post heavy)
target_include_directories(test_norm_goniod PRIVATE ${GN_POST_TEST_DIR} ${CMAKE_SOURCE_DIR}/tests/bsdf)
add_dependencies(test_norm_goniod gonio)
# gonio process: the stage runner through the real binary (several Walter fits, RADIANCE
# exports that build tensor trees: minutes, so heavy — the sanitizer pass leaves it out).
gn_test(test_process SOURCES ${GN_POST_TEST_DIR}/test_process.c ${GN_POST_TEST_DIR}/capture.c
        LIBS gn_post gn_bsdf gn_store PkgConfig::JANSSON PkgConfig::SQLITE3 TIMEOUT 900
        LABELS post heavy)
target_include_directories(test_process PRIVATE ${GN_POST_TEST_DIR} ${CMAKE_SOURCE_DIR}/tests/cli)
add_dependencies(test_process gonio)
# The slice cache of an isotropic interpolant: two-resolution tables and lookups against
# the interpolant's direct evaluation.
gn_test(test_srccache SOURCES ${GN_POST_TEST_DIR}/test_srccache.c LIBS gn_interp gn_post
        TIMEOUT 300 LABELS post)
target_include_directories(test_srccache PRIVATE ${CMAKE_SOURCE_DIR}/tests/interp)
# The cache's transmission reads between the outer ring of table centres and the rim,
# against a Lambertian sheet's exact values and albedo.
gn_test(test_srccache_rim SOURCES ${GN_POST_TEST_DIR}/test_srccache_rim.c LIBS gn_post
        LABELS post)
# R/T quadratures of several sources on threads (gonio ttree's albedo step).
gn_test(test_albedo_many SOURCES ${GN_POST_TEST_DIR}/test_albedo_many.c LIBS gn_post
        LABELS "post;tsan")
