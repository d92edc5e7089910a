# Benchmark programs: each prints its figures. Not tests; a smoke run of each is a ctest.
add_executable(bench_ingest bench_ingest.c)
target_link_libraries(bench_ingest PRIVATE gn_store m)
add_test(NAME bench_ingest_smoke COMMAND bench_ingest 200000 0.5)
set_tests_properties(bench_ingest_smoke PROPERTIES LABELS bench)
add_executable(bench_sim bench_sim.c)
target_link_libraries(bench_sim PRIVATE gn_sim m)
add_test(NAME bench_sim_smoke COMMAND bench_sim 45 1)
set_tests_properties(bench_sim_smoke PROPERTIES LABELS bench)
