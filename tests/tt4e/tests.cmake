# tt4e tests: a size-bounded TT4's spending across incident cells (ttree_build.c weights).
gn_test(test_tt4e_spend SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tt4e_spend.c LIBS gn_bsdf
        TIMEOUT 600 LABELS "ttree;tt4e;heavy")
target_include_directories(test_tt4e_spend PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf
                           ${CMAKE_SOURCE_DIR}/tests/ttree)
