# sim — the simulated instrument (DESIGN.md §4): world model on the injectable clock and
# the device-level sim drivers. One idea per file; reach.c (reachability) is shared with
# the scan planner (scan.c). Files are globbed (sim/*.c); the wire-level simulators
# (wire*.c) speak Modbus through libmodbus.
file(GLOB GN_SIM_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(gn_sim STATIC ${GN_SIM_SRC})
find_package(Threads REQUIRED)
target_include_directories(gn_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_sim PUBLIC gn_instrument gn_drivers gn_bsdf gn_base PkgConfig::INIH Threads::Threads
                      PRIVATE PkgConfig::LIBMODBUS m)
target_include_directories(gn_sim PRIVATE ${CMAKE_SOURCE_DIR}/drivers/modbus)
