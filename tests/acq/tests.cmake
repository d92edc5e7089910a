# acquisition error against measurement duration: gn_sim_measure (daemon/simmeasure.c) against
# the compiled program and the sample function; the report's acquisition rows (report/acq.c).
gn_test(test_acq_measure SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_acq_measure.c
        LIBS gn_daemon gn_post PkgConfig::SQLITE3 TIMEOUT 120 LABELS daemon acq)
gn_test(test_acq_report SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_acq_report.c
        LIBS gn_report gn_daemon gn_post PkgConfig::JANSSON PkgConfig::CAIRO TIMEOUT 300
        LABELS report acq)
