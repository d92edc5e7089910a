# ttree tests: the core (Shirley–Chiu, lookup, text, grid positions) and the builder.
gn_test(test_ttree_core SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_core.c LIBS gn_bsdf
        TIMEOUT 60 LABELS ttree)
