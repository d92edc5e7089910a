# TT3 build speed (issue 10 §5): the support mask's certain zones against the mask's
# long-double definition, and the interpolant's tables against its forward interpolation.
gn_test(test_t3speed_mask SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_t3speed_mask.c LIBS gn_interp
        TIMEOUT 300 LABELS interp)
add_dependencies(test_t3speed_mask gn_testdata)
