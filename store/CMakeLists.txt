add_library(gn_store STATIC open.c schema.c run.c writer.c read.c count.c artifact.c)
target_include_directories(gn_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_store PUBLIC gn_base PkgConfig::SQLITE3 PRIVATE m)
