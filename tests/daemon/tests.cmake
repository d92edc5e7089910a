# daemon/ tests (each engineer appends their own entries below).
find_package(Threads REQUIRED)

# ---- control server, sd_notify, gonio's daemon subcommands ------------------------------
# The server sources are compiled here into their own library so they can be tested
# against a scripted core (fake_core.c implements every gn_core_* function): the tests
# never link the real core. gonio_daemon_cli is a test-only front end for cli/cmd_daemon.c.
set(GN_SERVER_SOURCES ${CMAKE_SOURCE_DIR}/daemon/server.c ${CMAKE_SOURCE_DIR}/daemon/server_listen.c
    ${CMAKE_SOURCE_DIR}/daemon/server_client.c ${CMAKE_SOURCE_DIR}/daemon/server_req.c
    ${CMAKE_SOURCE_DIR}/daemon/server_status.c ${CMAKE_SOURCE_DIR}/daemon/notify.c)
add_library(gn_server_test STATIC ${GN_SERVER_SOURCES} ${CMAKE_CURRENT_LIST_DIR}/fake_core.c)
target_include_directories(gn_server_test PUBLIC ${CMAKE_SOURCE_DIR}/daemon ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(gn_server_test PUBLIC gn_proto gn_sim gn_base PkgConfig::JANSSON
                      Threads::Threads)

add_executable(gonio_daemon_cli ${CMAKE_CURRENT_LIST_DIR}/cli_main.c
               ${CMAKE_SOURCE_DIR}/cli/cmd_daemon.c ${CMAKE_SOURCE_DIR}/cli/args.c
               ${CMAKE_SOURCE_DIR}/daemon/paths.c)
target_include_directories(gonio_daemon_cli PRIVATE ${CMAKE_SOURCE_DIR}/cli ${CMAKE_SOURCE_DIR}/daemon
                           ${CMAKE_SOURCE_DIR}/sim ${CMAKE_SOURCE_DIR}/drivers
                           ${CMAKE_SOURCE_DIR}/instrument)
target_link_libraries(gonio_daemon_cli PRIVATE gn_proto gn_base PkgConfig::JANSSON m)

gn_test(test_server SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_server.c LIBS gn_server_test
        TIMEOUT 60 LABELS daemon)
gn_test(test_server_limits SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_server_limits.c
        LIBS gn_server_test TIMEOUT 60 LABELS daemon)
gn_test(test_notify SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_notify.c LIBS gn_server_test
        TIMEOUT 30 LABELS daemon)
gn_test(test_cli_daemon SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli_daemon.c LIBS gn_server_test
        TIMEOUT 60 LABELS daemon)
target_compile_definitions(test_cli_daemon PRIVATE
                           GN_DAEMON_CLI="$<TARGET_FILE:gonio_daemon_cli>")
add_dependencies(test_cli_daemon gonio_daemon_cli)

# ---- issue 8 §4: plan input and goniod's flags -------------------------------------------
gn_test(test_plan_input SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_plan_input.c LIBS gn_daemon
        TIMEOUT 120 LABELS daemon)
add_dependencies(test_plan_input gonio)
gn_test(test_goniod_args SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_goniod_args.c TIMEOUT 200
        LABELS daemon)
add_dependencies(test_goniod_args goniod)

# ---- coverage: every plan key's refusal, the accepted forms, goniod.ini errors ---------
gn_test(test_plan_errors SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_plan_errors.c LIBS gn_daemon
        TIMEOUT 60 LABELS daemon)
gn_test(test_goniod_usage SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_goniod_usage.c
        LIBS PkgConfig::SQLITE3 TIMEOUT 120 LABELS daemon)
add_dependencies(test_goniod_usage goniod)
# Default socket, database and config places for root and other users.
gn_test(test_paths SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_paths.c LIBS gn_daemon TIMEOUT 30
        LABELS daemon)
gn_test(test_notify_edges SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_notify_edges.c LIBS gn_daemon
        TIMEOUT 30 LABELS daemon)
