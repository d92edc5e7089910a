# pabopto — pab-opto "Mountain" text files: streaming reader and exact writer.
add_library(gn_pabopto STATIC header.c lines.c number.c reader.c writer.c)
target_include_directories(gn_pabopto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_pabopto PUBLIC gn_base PRIVATE m)
