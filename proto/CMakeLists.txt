# proto/ — the control protocol: framing, message validation, builders, the client library.
add_library(gn_proto STATIC lineq.c classes.c naming.c parse.c fields.c utc.c build.c encode.c
            client.c client_io.c client_connect.c)
target_include_directories(gn_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_proto PUBLIC gn_base PkgConfig::JANSSON PRIVATE m)
