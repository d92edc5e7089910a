# Recording wrapper and replay drivers (drivers/record.c, replay.c, xjson.c) on the sim
# devices, virtual clock: a second or two.
gn_test(test_record SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_record.c LIBS gn_sim gn_drivers
        TIMEOUT 60 LABELS drivers)
# The transcript table (store/transcript.c): round trip, atomicity, migration 3 → 4.
gn_test(test_store_transcript SOURCES ${CMAKE_CURRENT_LIST_DIR}/../store/test_store_transcript.c
        LIBS gn_store gn_drivers PkgConfig::SQLITE3 TIMEOUT 60 LABELS store)
