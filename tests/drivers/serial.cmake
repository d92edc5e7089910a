# Transports (gn_tr) and the serial driver family (drivers/serial/) against the line
# simulators (sim/wire_line*.c). Threaded tests carry the tsan label.
gn_test(test_tr_fd SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tr_fd.c LIBS gn_drivers pthread
        TIMEOUT 30 LABELS drivers tsan)
gn_test(test_tr_net SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tr_net.c LIBS gn_drivers pthread
        TIMEOUT 30 LABELS drivers tsan)
# libserialport on umockdev (notes/drivers.md §2): LD_PRELOAD through umockdev-wrapper;
# exit 77 only when umockdev cannot set up (it says why). Built like gn_test, but run
# only under the wrapper.
add_executable(test_tr_sp ${CMAKE_CURRENT_LIST_DIR}/test_tr_sp.c)
target_link_libraries(test_tr_sp PRIVATE gn_drivers PkgConfig::UMOCKDEV pthread m)
target_compile_definitions(test_tr_sp PRIVATE GN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_include_directories(test_tr_sp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME test_tr_sp COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:test_tr_sp>)
# Under GN_SANITIZE the wrapper's LD_PRELOAD library comes before the ASan runtime.
set_tests_properties(test_tr_sp PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 30 LABELS drivers
                     ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0")
foreach(t lamp shutter lockin)
  gn_test(test_serial_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_serial_${t}.c
          LIBS gn_sim gn_drivers pthread TIMEOUT 60 LABELS drivers tsan)
endforeach()
gn_test(test_serial_protocol SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_serial_protocol.c
        LIBS gn_drivers TIMEOUT 30 LABELS drivers)
gn_test(test_tr_opts SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tr_opts.c LIBS gn_drivers
        TIMEOUT 30 LABELS drivers)
