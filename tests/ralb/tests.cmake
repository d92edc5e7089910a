# The interpolant's reflection albedo at grazing incidence (issue 10 §5: R(θi) within 2 %):
# the grazing fill of interp/hole.c by hand, and R(θi) on gen_mountain's walter-iso.
gn_test(test_ralb_albedo SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ralb_albedo.c LIBS gn_interp
        TIMEOUT 300 LABELS interp)
# Not a test: the albedo budget per measured incidence (the diagnosis behind the fill).
add_executable(ralb_budget ${CMAKE_CURRENT_LIST_DIR}/ralb_budget.c)
target_include_directories(ralb_budget PRIVATE ${CMAKE_SOURCE_DIR}/interp)
target_link_libraries(ralb_budget PRIVATE gn_interp gn_pabopto m)
