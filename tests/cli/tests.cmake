gn_test(test_cli_roundtrip SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_roundtrip.c
        LIBS PkgConfig::SQLITE3)
add_dependencies(test_cli_roundtrip gonio)
gn_test(test_cli_errors SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_errors.c
        LIBS PkgConfig::SQLITE3)
add_dependencies(test_cli_errors gonio)
# Issue 8 §4 input regressions.
gn_test(test_cli_args SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_args.c)
add_dependencies(test_cli_args gonio)
gn_test(test_cli_plan_ini SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_plan_ini.c TIMEOUT 300)
add_dependencies(test_cli_plan_ini gonio)
gn_test(test_cli_utf8 SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_utf8.c LIBS PkgConfig::SQLITE3)
add_dependencies(test_cli_utf8 gonio)
gn_test(test_cli_import_refuse SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_import_refuse.c
        LIBS PkgConfig::SQLITE3)
add_dependencies(test_cli_import_refuse gonio)
# gonio interp / ttree / klems / eval on their files (issue 10).
gn_test(test_table_cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_table_cli.c
        LIBS gn_bsdf PkgConfig::JANSSON TIMEOUT 600 LABELS "post;heavy")
target_include_directories(test_table_cli PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf)
add_dependencies(test_table_cli gonio gn_testdata)
# gonio ttree --deep (TT4 local refinement) through the binary (issue 10).
gn_test(test_ttree_deep_cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_deep_cli.c
        LIBS gn_bsdf PkgConfig::JANSSON TIMEOUT 300 LABELS post)
target_include_directories(test_ttree_deep_cli PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf)
add_dependencies(test_ttree_deep_cli gonio)
gn_test(test_ttree_tt4_interp SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_tt4_interp.c
        LIBS PkgConfig::JANSSON TIMEOUT 900 LABELS "post;heavy")
add_dependencies(test_ttree_tt4_interp gonio gn_testdata)
# The acceptance pass on interp / ttree / klems / eval: bad input, one line, outputs whole.
gn_test(test_accept10 SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_accept10.c TIMEOUT 60 LABELS cli)
add_dependencies(test_accept10 gonio)
# gonio ttree's energy check (R + T > 1 named) on Lambertian fits through the binary.
gn_test(test_ttree_energy SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_energy.c
        LIBS PkgConfig::JANSSON TIMEOUT 60 LABELS cli)
add_dependencies(test_ttree_energy gonio)
