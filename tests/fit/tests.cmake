# fit module tests: recovery on the shared and synthetic sets, the stiff cases, flags on
# misfits, invariances and rank deficiency, JSON round trip, exports.
# iso, stiff and flags fit hundreds of thousands of samples: label "heavy", which the
# sanitizer suite leaves out (they take minutes under ASan); the plain suite runs them.
foreach(t iso stiff flags)
  gn_test(test_fit_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_fit_${t}.c LIBS gn_fit
          TIMEOUT 900 LABELS "fit;heavy")
endforeach()
foreach(t invar rank)
  gn_test(test_fit_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_fit_${t}.c LIBS gn_fit
          TIMEOUT 300 LABELS fit)
endforeach()

# A private gonio with the fit subcommands (cli/main.c is wired by the lead).
add_executable(gonio_fit_test ${CMAKE_CURRENT_LIST_DIR}/gonio_fit_main.c
               ${CMAKE_SOURCE_DIR}/cli/args.c ${CMAKE_SOURCE_DIR}/cli/cmd_import.c
               ${CMAKE_SOURCE_DIR}/cli/cmd_fit.c ${CMAKE_SOURCE_DIR}/cli/cmd_eval.c
               ${CMAKE_SOURCE_DIR}/cli/input.c)
target_include_directories(gonio_fit_test PRIVATE ${CMAKE_SOURCE_DIR}/cli)
target_link_libraries(gonio_fit_test PRIVATE gn_post gn_interp gn_fit gn_store gn_pabopto gn_base
                      PkgConfig::JANSSON m)

# Smoke run of the fit benchmark (bench/bench_fit.c; the full 1 M run is by hand). Also
# "heavy": 2 minutes under ASan+UBSan, where the fit code runs in the other fit tests.
add_test(NAME bench_fit_smoke COMMAND bench_fit 50000 10)
set_tests_properties(bench_fit_smoke PROPERTIES LABELS "bench;heavy")
gn_test(test_fit_cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_fit_cli.c TIMEOUT 300 LABELS fit)
add_dependencies(test_fit_cli gonio_fit_test)
