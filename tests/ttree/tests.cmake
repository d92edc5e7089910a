# ttree tests: the core (Shirley–Chiu, lookup, text, grid positions) and the builder.
gn_test(test_ttree_core SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_core.c LIBS gn_bsdf
        TIMEOUT 60 LABELS ttree)
foreach(t tt3 tt4)
  gn_test(test_ttree_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_${t}.c
          LIBS gn_bsdf TIMEOUT 300 LABELS "ttree;heavy")
  target_include_directories(test_ttree_${t} PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf)
endforeach()
gn_test(test_ttree_small SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_small.c LIBS gn_bsdf
        TIMEOUT 120 LABELS ttree)
target_include_directories(test_ttree_small PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf)
gn_test(test_ttree_deep SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_deep.c LIBS gn_bsdf
        TIMEOUT 300 LABELS ttree)
target_include_directories(test_ttree_deep PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf)
gn_test(test_ttree_reuse SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_reuse.c LIBS gn_bsdf
        TIMEOUT 300 LABELS ttree)
gn_test(test_ttree_fmt SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_fmt.c LIBS gn_bsdf
        TIMEOUT 120 LABELS ttree)
gn_test(test_ttree_cap SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_cap.c LIBS gn_bsdf
        TIMEOUT 300 LABELS ttree)
target_include_directories(test_ttree_cap PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf)
gn_test(test_ttree_graze SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_graze.c LIBS gn_bsdf
        TIMEOUT 120 LABELS ttree)
target_include_directories(test_ttree_graze PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf)
gn_test(test_ttree_nodecap SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_nodecap.c LIBS gn_bsdf
        TIMEOUT 600 LABELS "ttree;tsan")
target_include_directories(test_ttree_nodecap PRIVATE ${CMAKE_SOURCE_DIR}/tests/bsdf)
gn_test(test_ttree_parts SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ttree_parts.c LIBS gn_bsdf
        TIMEOUT 300 LABELS "ttree;tsan")
