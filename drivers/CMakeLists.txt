# drivers — the device API, the registry of hardware drivers, transports, recording and
# replay; one folder per hardware driver family (modbus/, serial/, usb/).
add_library(gn_drivers STATIC device.c geometry.c instr.c registry.c)
target_include_directories(gn_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_drivers PUBLIC gn_base PRIVATE m)
