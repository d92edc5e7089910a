gn_test(test_core SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_core.c LIBS gn_daemon PkgConfig::SQLITE3
        TIMEOUT 180 LABELS daemon)
gn_test(test_crash SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_crash.c LIBS gn_daemon PkgConfig::SQLITE3
        TIMEOUT 300 LABELS daemon)
add_test(NAME test_crash_soak COMMAND test_crash)
set_tests_properties(test_crash_soak PROPERTIES ENVIRONMENT GN_CRASH_ROUNDS=200 LABELS soak
                     TIMEOUT 3600)
gn_test(test_goniod_e2e SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_goniod_e2e.c
        LIBS gn_daemon gn_pabopto PkgConfig::SQLITE3 TIMEOUT 600 LABELS daemon)
add_dependencies(test_goniod_e2e gonio goniod)
add_test(NAME test_goniod_e2e_two_day COMMAND test_goniod_e2e)
set_tests_properties(test_goniod_e2e_two_day PROPERTIES LABELS soak TIMEOUT 3600 ENVIRONMENT
                     GN_E2E_PLAN=${CMAKE_SOURCE_DIR}/etc/plans/two-day-transmitting.json)
gn_test(test_suspend SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_suspend.c LIBS gn_daemon
        PkgConfig::SQLITE3 TIMEOUT 300 LABELS daemon)
gn_test(test_wqueue SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_wqueue.c LIBS gn_daemon PkgConfig::SQLITE3
        TIMEOUT 120 LABELS daemon)
gn_test(test_onfault SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_onfault.c LIBS gn_daemon PkgConfig::SQLITE3
        TIMEOUT 300 LABELS daemon)
gn_test(test_safety SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_safety.c LIBS gn_daemon PkgConfig::SQLITE3
        TIMEOUT 300 LABELS daemon)
gn_test(test_goniod_notify SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_goniod_notify.c TIMEOUT 120
        LABELS daemon)
add_dependencies(test_goniod_notify goniod)
gn_test(test_submit_async SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_submit_async.c LIBS gn_daemon
        PkgConfig::SQLITE3 TIMEOUT 300 LABELS daemon)
gn_test(test_plan_count SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_plan_count.c LIBS gn_daemon
        PkgConfig::SQLITE3 TIMEOUT 120 LABELS daemon)
add_test(NAME test_goniod_e2e_count COMMAND test_goniod_e2e)
set_tests_properties(test_goniod_e2e_count PROPERTIES LABELS daemon TIMEOUT 120 ENVIRONMENT
                     "GN_E2E_PLAN=${CMAKE_CURRENT_LIST_DIR}/plan_count.json;GN_E2E_SAMPLES=436")
# Start-up recovery on hand-edited databases: checkpoint discard, refusals with messages.
gn_test(test_recover SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_recover.c LIBS gn_daemon
        PkgConfig::SQLITE3 TIMEOUT 120 LABELS daemon)
# The writer thread after a database error: sticky, refusals with its message, drops.
gn_test(test_wqueue_fail SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_wqueue_fail.c LIBS gn_daemon
        PkgConfig::SQLITE3 TIMEOUT 60 LABELS daemon)
# on_fault: a dead lamp with "fail", a drifting lamp with "flag" against its clean run.
gn_test(test_onfault_more SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_onfault_more.c LIBS gn_daemon
        PkgConfig::SQLITE3 TIMEOUT 120 LABELS daemon)
# Single steps on a simulated rig: refusals, warm-up give-up and interruption, dark counts.
gn_test(test_exec SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_exec.c LIBS gn_daemon TIMEOUT 60
        LABELS daemon)
# Core refusals: uncollected async outcome, lock file, pause while suspended, double abort.
gn_test(test_core_refusals SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_core_refusals.c LIBS gn_daemon
        PkgConfig::SQLITE3 TIMEOUT 120 LABELS daemon)
# The watchers' event queue (bounded, oldest dropped, all stored) and the start_at wait.
gn_test(test_core_events SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_core_events.c LIBS gn_daemon
        PkgConfig::SQLITE3 TIMEOUT 120 LABELS daemon)
