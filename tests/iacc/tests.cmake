# The interpolant's transmission tails (issue 10 §5): log RMS against the reference model
# where the Walter BTDF ends (the support masks of interp/), albedo, file and table paths.
gn_test(test_iacc_tlog SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_iacc_tlog.c LIBS gn_interp
        TIMEOUT 300 LABELS interp)
