gn_test(test_geometry SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_geometry.c LIBS gn_instrument)
include(${CMAKE_CURRENT_LIST_DIR}/rec.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/usb.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/modbus.cmake)
