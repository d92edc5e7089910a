# Test data: gen_mountain writes the synthetic Mountain sets (walter-iso, thin-sheet, aniso)
# into the build tree at build time, so the data tests need nothing outside the repository.
add_executable(gen_mountain ${CMAKE_CURRENT_LIST_DIR}/gen_mountain.c)
target_include_directories(gen_mountain PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../bsdf)
target_link_libraries(gen_mountain PRIVATE gn_bsdf gn_pabopto gn_base m)
add_custom_command(OUTPUT ${GN_TESTDATA_DIR}/mountain/stamp
                   COMMAND gen_mountain ${GN_TESTDATA_DIR}
                   DEPENDS gen_mountain
                   COMMENT "Generating the synthetic Mountain test data in ${GN_TESTDATA_DIR}")
add_custom_target(gn_testdata ALL DEPENDS ${GN_TESTDATA_DIR}/mountain/stamp)
