# Transports (gn_tr) and the serial driver family (drivers/serial/) against the line
# simulators (sim/wire_line*.c). Threaded tests carry the tsan label.
gn_test(test_tr_fd SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tr_fd.c LIBS gn_drivers pthread
        TIMEOUT 30 LABELS drivers tsan)
gn_test(test_tr_net SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tr_net.c LIBS gn_drivers pthread
        TIMEOUT 30 LABELS drivers tsan)
