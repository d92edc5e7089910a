gn_test(test_base SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_base.c LIBS gn_base)
gn_test(test_text SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_text.c LIBS gn_base)
