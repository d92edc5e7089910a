# sim tests: axis kinematics and limits, the detector's noise/gain/stream model, lamp with
# monitor, determinism by seed, every injected fault through the gn_* wrappers, and config
# loading. All on a virtual clock: a few seconds in total, also under ASan+UBSan.
foreach(t axis detector lamp seed faults config)
  gn_test(test_sim_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_sim_${t}.c LIBS gn_sim
          TIMEOUT 60 LABELS sim)
endforeach()
gn_test(test_scan SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_scan.c LIBS gn_sim TIMEOUT 120 LABELS sim)
gn_test(test_sim_walter SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_sim_walter.c LIBS gn_pabopto
        TIMEOUT 300 LABELS sim)
add_dependencies(test_sim_walter gonio)
gn_test(test_sim_rigfault SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_sim_rigfault.c LIBS gn_sim
        TIMEOUT 120 LABELS sim)
gn_test(test_sim_xml SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_sim_xml.c LIBS gn_sim gn_bsdf
        TIMEOUT 60 LABELS sim)
