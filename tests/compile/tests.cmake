# Plan compiler tests: the optimised scan builder, reachability and 2-opt against the
# pre-optimisation reference (scan_ref.c) and golden program digests; the compiled-size
# limits; the resume hash against instrument configs.
gn_test(test_compile_ref SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_compile_ref.c
        ${CMAKE_CURRENT_LIST_DIR}/scan_ref.c LIBS gn_daemon TIMEOUT 300 LABELS compile)
# (not "daemon": single-threaded numerics, 4 min under TSan; the compiler's two threads
# run under TSan in the two tests below)
gn_test(test_compile_limits SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_compile_limits.c
        LIBS gn_daemon TIMEOUT 120 LABELS daemon compile)
gn_test(test_compile_hash SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_compile_hash.c
        LIBS gn_daemon TIMEOUT 300 LABELS daemon compile)
# The compiler's problems with their paths and messages (soft limits, isotropic φ).
gn_test(test_compile_problems SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_compile_problems.c
        LIBS gn_daemon TIMEOUT 60 LABELS daemon compile)
