# Representations and their error figures (post/repr.c, post/heldout.c).
gn_test(test_heldout SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_heldout.c LIBS gn_post gn_bsdf
        LABELS "repr;tsan")
