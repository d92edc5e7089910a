# post/ — the post-capture chain: normalisation (raw capture → BSDF) for now.
add_library(gn_post STATIC series.c dark.c beam.c cal.c normalise.c)
target_include_directories(gn_post PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_post PUBLIC gn_store gn_base PRIVATE PkgConfig::JANSSON m)
