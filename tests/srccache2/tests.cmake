# srccache2 tests: the anisotropic slice cache (post/srccache2.c) against the interpolant it
# tabulates (a synthetic anisotropic set built in the test) and against the reference model
# (tests/bsdf/bsdf_ref.h) through the cache's slice_eval fallback; bitwise reciprocity.
gn_test(test_srccache2 SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_srccache2.c
        LIBS gn_post gn_interp TIMEOUT 300 LABELS srccache2)
