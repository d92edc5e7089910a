# interpolant load + build speed (issue 10 §5): the Mountain files parsed and weighed on
# threads against a hand-built sequential reference; malformed files named with their line.
gn_test(test_load_files SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_load_files.c
        LIBS gn_fit LABELS fit tsan)
