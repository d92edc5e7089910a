add_library(gn_store STATIC open.c schema.c run.c writer.c read.c count.c artifact.c
            transcript.c)
target_include_directories(gn_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# transcript.c reads gn_xrec's fields (drivers.h, header only: no link to gn_drivers)
target_include_directories(gn_store PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../drivers)
target_link_libraries(gn_store PUBLIC gn_base PkgConfig::SQLITE3 PRIVATE m)
