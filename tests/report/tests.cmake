# report tests: `gonio report` through the real binary on a small synthetic goniod capture
# (tests/post/capture.c), checked against the database and the artifact files read directly.
# heavy: the stages it runs first (the ttree stage alone ~20 s) put it over 20 s.
set(GN_REPORT_TEST_DIR ${CMAKE_CURRENT_LIST_DIR})
gn_test(test_report SOURCES ${GN_REPORT_TEST_DIR}/test_report.c ${CMAKE_SOURCE_DIR}/tests/post/capture.c
        LIBS gn_bsdf gn_store PkgConfig::JANSSON PkgConfig::SQLITE3 PkgConfig::CAIRO TIMEOUT 300
        LABELS report heavy)
target_include_directories(test_report PRIVATE ${CMAKE_SOURCE_DIR}/tests/post ${CMAKE_SOURCE_DIR}/tests/cli)
add_dependencies(test_report gonio)
