gn_test(test_geometry SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_geometry.c LIBS gn_drivers)
include(${CMAKE_CURRENT_LIST_DIR}/serial.cmake)
