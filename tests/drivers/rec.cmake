# Recording wrapper and replay drivers (drivers/record.c, replay.c, xjson.c) on the sim
# devices, virtual clock: a second or two.
gn_test(test_record SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_record.c LIBS gn_sim gn_drivers
        TIMEOUT 60 LABELS drivers)
