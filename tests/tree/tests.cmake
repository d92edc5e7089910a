# tree tests: TT3 energy at exactly normal incidence under a size bound (tt_centre_even).
gn_test(test_tree_normal SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tree_normal.c LIBS gn_bsdf
        TIMEOUT 120 LABELS "tree;ttree")
target_include_directories(test_tree_normal PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf
                           ${CMAKE_SOURCE_DIR}/tests/ttree)
