# USB photometer head (drivers/usb/): frames against hand-written bytes; the driver over
# the tunnel against the wire simulator (threads: tsan label); the libusb seam replayed
# by umockdev from the hand-written tests/data/usb/head.umockdev + head.ioctl.
gn_test(test_usb_protocol SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_usb_protocol.c
        LIBS gn_drivers TIMEOUT 30 LABELS drivers usb)
gn_test(test_usb_tunnel SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_usb_tunnel.c
        LIBS gn_sim TIMEOUT 60 LABELS drivers usb tsan)
