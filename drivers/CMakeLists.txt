# drivers — the device API, the registry of hardware drivers, transports, recording and
# replay (drivers/*.c); one folder per hardware driver family (modbus/, serial/, usb/,
# each api*.c + protocol*.c). Files are globbed: a new family folder needs no edit here.
file(GLOB GN_DRIVERS_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c
     ${CMAKE_CURRENT_SOURCE_DIR}/modbus/*.c ${CMAKE_CURRENT_SOURCE_DIR}/serial/*.c
     ${CMAKE_CURRENT_SOURCE_DIR}/usb/*.c)
add_library(gn_drivers STATIC ${GN_DRIVERS_SRC})
target_include_directories(gn_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(gn_drivers PUBLIC gn_base PkgConfig::JANSSON
                      PRIVATE PkgConfig::LIBMODBUS PkgConfig::LIBSERIALPORT PkgConfig::LIBUSB
                      Threads::Threads m)
