# Fuzzing (tests/fuzz/): one libFuzzer target per parser of untrusted input. Every build
# replays the seed corpus and every kept crash (regress/<target>/) through a standalone
# main (replay_<target>, tests fuzz_replay_<target>); with -DGN_FUZZ=ON and clang
# (scripts/run fuzz, build-fuzz/) the targets are also built as fuzzers (fuzz_<target>)
# and the tests labelled "fuzz" run each for a bounded number of executions.
set(GN_FUZZ_DIR ${CMAKE_CURRENT_LIST_DIR})
# Executions per target (1.05 M in all, ~10 s each here; the INI loaders are the slowest).
set(GN_FUZZ_TARGETS pab plan lineq request goniod_ini sim_ini)
set(GN_FUZZ_RUNS_pab 250000)
set(GN_FUZZ_RUNS_plan 200000)
set(GN_FUZZ_RUNS_lineq 200000)
set(GN_FUZZ_RUNS_request 250000)
set(GN_FUZZ_RUNS_goniod_ini 100000)
set(GN_FUZZ_RUNS_sim_ini 50000)
set(GN_FUZZ_DICT_plan plan.dict)
set(GN_FUZZ_DICT_lineq proto.dict)
set(GN_FUZZ_DICT_request proto.dict)
set(GN_FUZZ_DICT_goniod_ini ini.dict)
set(GN_FUZZ_DICT_sim_ini ini.dict)
set(GN_FUZZ_LIBS_pab gn_pabopto)
set(GN_FUZZ_LIBS_plan gn_daemon)
set(GN_FUZZ_LIBS_lineq gn_proto)
set(GN_FUZZ_LIBS_request gn_proto)
set(GN_FUZZ_LIBS_goniod_ini gn_daemon)
set(GN_FUZZ_LIBS_sim_ini gn_sim)
add_custom_target(gn_fuzzers)
foreach(t ${GN_FUZZ_TARGETS})
  add_executable(replay_${t} ${GN_FUZZ_DIR}/fuzz_${t}.c ${GN_FUZZ_DIR}/replay_main.c)
  target_compile_definitions(replay_${t} PRIVATE _GNU_SOURCE)
  target_include_directories(replay_${t} PRIVATE ${GN_FUZZ_DIR} ${CMAKE_SOURCE_DIR}/daemon)
  target_link_libraries(replay_${t} PRIVATE ${GN_FUZZ_LIBS_${t}} m)
  add_test(NAME fuzz_replay_${t}
           COMMAND replay_${t} ${GN_FUZZ_DIR}/corpus/${t} ${GN_FUZZ_DIR}/regress/${t})
  set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 120 LABELS fuzz-replay)
  if(GN_FUZZ)
    add_executable(fuzz_${t} ${GN_FUZZ_DIR}/fuzz_${t}.c)
    target_compile_definitions(fuzz_${t} PRIVATE _GNU_SOURCE)
    target_include_directories(fuzz_${t} PRIVATE ${GN_FUZZ_DIR} ${CMAKE_SOURCE_DIR}/daemon)
    target_link_libraries(fuzz_${t} PRIVATE ${GN_FUZZ_LIBS_${t}} m)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    add_dependencies(gn_fuzzers fuzz_${t})
    # New inputs go to a corpus in the build tree (seeded from the kept one), crashes to
    # fuzz-artifacts/<target>/: copy a crash into regress/<target>/ once it is fixed.
    set(work ${CMAKE_BINARY_DIR}/fuzz-corpus/${t})
    set(art ${CMAKE_BINARY_DIR}/fuzz-artifacts/${t})
    file(MAKE_DIRECTORY ${work} ${art})
    set(dict)
    if(GN_FUZZ_DICT_${t})
      set(dict -dict=${GN_FUZZ_DIR}/${GN_FUZZ_DICT_${t}})
    endif()
    add_test(NAME fuzz_${t}
             COMMAND fuzz_${t} -runs=${GN_FUZZ_RUNS_${t}} -max_len=4096 -timeout=10
                     -rss_limit_mb=1024 -print_final_stats=1 ${dict} -artifact_prefix=${art}/
                     ${work} ${GN_FUZZ_DIR}/corpus/${t})
    set_tests_properties(fuzz_${t} PROPERTIES TIMEOUT 600 LABELS fuzz)
  endif()
endforeach()
