# USB photometer head (drivers/usb/): frames against hand-written bytes; the driver over
# the tunnel against the wire simulator (threads: tsan label); the libusb seam replayed
# by umockdev from the hand-written tests/data/usb/head.umockdev + head.ioctl.
gn_test(test_usb_protocol SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_usb_protocol.c
        LIBS gn_drivers TIMEOUT 30 LABELS drivers usb)
gn_test(test_usb_tunnel SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_usb_tunnel.c
        LIBS gn_sim TIMEOUT 60 LABELS drivers usb tsan)
# The umockdev test is not a plain gn_test: its one ctest entry runs it under umockdev-run.
add_executable(test_usb_umockdev ${CMAKE_CURRENT_LIST_DIR}/test_usb_umockdev.c)
target_link_libraries(test_usb_umockdev PRIVATE gn_drivers m)
target_include_directories(test_usb_umockdev PRIVATE ${CMAKE_SOURCE_DIR}/tests)
set(GN_USB_DATA ${CMAKE_SOURCE_DIR}/tests/data/usb)
add_test(NAME test_usb_umockdev
         COMMAND ${UMOCKDEV_RUN} --device ${GN_USB_DATA}/head.umockdev
                 --ioctl /dev/bus/usb/001/002=${GN_USB_DATA}/head.ioctl
                 -- $<TARGET_FILE:test_usb_umockdev>)
# umockdev's LD_PRELOAD comes before the ASan runtime (GN_SANITIZE): tell ASan that is fine.
set_tests_properties(test_usb_umockdev PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 30
                     LABELS "drivers;usb" ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0")
