# tlog tests: the tensor-tree builder's log error (opts.log_weight) on a transmission tree.
gn_test(test_tlog_tt3 SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tlog_tt3.c LIBS gn_bsdf
        TIMEOUT 120 LABELS ttree)
target_include_directories(test_tlog_tt3 PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf
                           ${CMAKE_SOURCE_DIR}/tests/ttree)
