add_library(gn_base STATIC err.c log.c fmt.c clock.c text.c file.c outfile.c)
target_include_directories(gn_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
