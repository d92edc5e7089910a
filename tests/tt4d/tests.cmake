# tt4d tests: value precision (gn_ttree_opts.digits) and the size-bound search at a fixed bound.
gn_test(test_tt4d_bound SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tt4d_bound.c LIBS gn_bsdf
        TIMEOUT 120 LABELS "ttree;tt4d")
target_include_directories(test_tt4d_bound PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf
                           ${CMAKE_SOURCE_DIR}/tests/ttree)
