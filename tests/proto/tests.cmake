# proto/ tests: framer, request validation, builders/encoder/time, client against a
# scripted in-process server.
find_package(Threads REQUIRED)
gn_test(test_proto_lineq SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_proto_lineq.c LIBS gn_proto
        TIMEOUT 60 LABELS proto)
gn_test(test_proto_parse SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_proto_parse.c LIBS gn_proto
        TIMEOUT 60 LABELS proto)
gn_test(test_proto_encode SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_proto_encode.c LIBS gn_proto
        TIMEOUT 60 LABELS proto)
gn_test(test_proto_client SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_proto_client.c
        LIBS gn_proto Threads::Threads TIMEOUT 60 LABELS proto)
# Quoting and type names in messages, every UTC field, the request envelope, the client's
# banner/reply/connect edges on socketpairs.
gn_test(test_proto_edges SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_proto_edges.c LIBS gn_proto
        TIMEOUT 60 LABELS proto)
