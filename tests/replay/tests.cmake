# gonio replay: transcripts recorded by goniod's core, replayed identically, divergences
# caught; a virtual re-measurement with the run's interpolant as the sample.
gn_test(test_replay_cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_replay_cli.c
        LIBS gn_daemon gn_post PkgConfig::SQLITE3 TIMEOUT 300 LABELS daemon replay)
add_dependencies(test_replay_cli gonio)
