gn_test(test_core SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_core.c LIBS gn_daemon PkgConfig::SQLITE3
        TIMEOUT 180 LABELS daemon)
gn_test(test_crash SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_crash.c LIBS gn_daemon PkgConfig::SQLITE3
        TIMEOUT 300 LABELS daemon)
add_test(NAME test_crash_soak COMMAND test_crash)
set_tests_properties(test_crash_soak PROPERTIES ENVIRONMENT GN_CRASH_ROUNDS=200 LABELS soak
                     TIMEOUT 3600)
