# The interpolant's reflection albedo at grazing incidence (issue 10 §5: R(θi) within 2 %):
# the grazing fill of interp/hole.c by hand, and R(θi) on gen_mountain's walter-iso.
gn_test(test_ralb_albedo SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ralb_albedo.c LIBS gn_interp
        TIMEOUT 300 LABELS interp)
