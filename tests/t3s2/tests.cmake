# TT3 build speed, second stop (issue 10 §5): the interpolant's tables' splats (the 8×8
# blocks they skip) against a direct long-double sum of the lobes at every cell.
gn_test(test_t3s2_splat SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_t3s2_splat.c LIBS gn_interp
        TIMEOUT 300 LABELS interp)
add_dependencies(test_t3s2_splat gn_testdata)
