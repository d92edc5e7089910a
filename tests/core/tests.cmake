gn_test(test_core SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_core.c LIBS gn_daemon PkgConfig::SQLITE3
        TIMEOUT 180 LABELS daemon)
