# tt4d tests: the tree text's shortest number form, and the byte-bounded TT4/TT3 trees it buys.
gn_test(test_tt4d_fmt SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tt4d_fmt.c LIBS gn_bsdf
        TIMEOUT 60 LABELS "ttree;tt4d")
target_include_directories(test_tt4d_fmt PRIVATE ${CMAKE_SOURCE_DIR}/bsdf)
