# daemon/ — goniod's library (plans, compiler, sequencer, control) and the goniod binary.
add_library(gn_daemon STATIC jsonv.c plan.c plan_dup.c compile.c compile_limits.c compile_scans.c phash.c
  exec.c beamscan.c wqueue.c core.c seq.c config.c paths.c simmeasure.c
  server.c server_listen.c server_client.c server_req.c server_status.c notify.c)
target_include_directories(gn_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(gn_daemon PUBLIC gn_proto gn_sim gn_instrument gn_store gn_drivers gn_base PkgConfig::JANSSON
                      PkgConfig::SQLITE3 Threads::Threads PRIVATE PkgConfig::INIH m)

add_executable(goniod goniod.c)
target_link_libraries(goniod PRIVATE gn_daemon m)
