# instrument — what is true of the gonio whatever drives it: model, geometry, reach,
# routes, scan patterns, move procedures and gn_instr over the device API.
file(GLOB GN_INSTRUMENT_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(gn_instrument STATIC ${GN_INSTRUMENT_SRC})
target_include_directories(gn_instrument PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_instrument PUBLIC gn_drivers gn_base PRIVATE m)
