# goniod end to end on the real drivers: etc/goniod-wire.ini against `gonio sim --serve`
# (a child process at the ini's fixed loopback ports and /tmp/gonio-wire ptys), compared
# with the sim backend. About a minute of wall time (the simulator at 10x): label heavy,
# so the sanitizer passes leave it out.
gn_test(test_wire_goniod SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_wire_goniod.c
        LIBS gn_daemon PkgConfig::SQLITE3 TIMEOUT 600 LABELS wire heavy)
add_dependencies(test_wire_goniod gonio)
# Fixed ports: never two at once.
set_tests_properties(test_wire_goniod PROPERTIES RUN_SERIAL TRUE)
