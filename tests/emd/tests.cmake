# exact transport (interp/plan.c) on problems larger than its sparse pricing set, checked by
# an LP dual certificate the test computes itself (Bellman–Ford on the residual graph), on
# random, sphere-geometry and degenerate cases, and a lobe-set plan with its cost by hand.
gn_test(test_emd_cert SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_emd_cert.c LIBS gn_interp
        TIMEOUT 120 LABELS "interp;emd")
