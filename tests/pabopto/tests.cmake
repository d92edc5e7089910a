# pabopto tests: number parser vs strtod, synthetic files (errors and accepted forms),
# the real example files with a write/read round trip, and bounded-memory streaming.
gn_test(test_pab_number SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_pab_number.c LIBS gn_pabopto)
gn_test(test_pab_synth SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_pab_synth.c LIBS gn_pabopto)
gn_test(test_pab_data SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_pab_data.c LIBS gn_pabopto)
# Streaming a generated 300 MB file through a pipe: ~1.3 s (RelWithDebInfo), ~2.7 s under
# ASan+UBSan, so it stays in the default suite.
gn_test(test_pab_stream SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_pab_stream.c LIBS gn_pabopto
        TIMEOUT 120)
# Issue 8 §4: #datapoints_in_file, BOM, CR-only, hexadecimal, conflicting incident keys,
# UTF-8 and control characters in the header.
gn_test(test_pab_checks SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_pab_checks.c LIBS gn_pabopto)
