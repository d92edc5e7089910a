# solid-angle weights (fit/weights.c): the threaded weighing against one thread bit for
# bit, and every weight against a brute-force k-nearest-neighbour reference.
gn_test(test_weights_threads SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_weights_threads.c
        LIBS gn_fit LABELS fit)
