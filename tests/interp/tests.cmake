# interp module tests: exact transport against a brute-force LP, mesh counts derived by
# hand and degenerate incident sets, the shared-style data sets against truth.txt and the
# reference model (also at unmeasured incidences), a two-lobe material, albedo, file
# round trip and corruption; a goniod-like capture whose peak patch misses the refracted
# peak (the albedo at every measured incidence against the model's quadrature).
# A mirror peak narrower than the detector's shadow (shadow): widths borrowed from a
# neighbouring incidence, R(0°) and the peak against the quadrature and the reference.
# Transmission up to the cone where the BTDF stops (tedge): the tail against the reference.
foreach(t emd mesh twolobe peakpatch tedge)
  gn_test(test_interp_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_interp_${t}.c LIBS gn_interp
          TIMEOUT 300 LABELS interp)
endforeach()
# the full walter-iso and aniso sets: a few seconds each, minutes under ASan
foreach(t iso aniso)
  gn_test(test_interp_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_interp_${t}.c LIBS gn_interp
          TIMEOUT 300 LABELS "interp;heavy")
endforeach()
# reciprocity of reflection: eval, slice source and slice cache in both argument orders,
# the error in the worse order against the reference model within the derived bound
gn_test(test_interp_recip SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_interp_recip.c
        LIBS gn_interp gn_post TIMEOUT 300 LABELS interp)
# past the data's most grazing exit angle: the cap at the edge, energy at grazing incidence
# by reciprocity on a Lambertian material (R = kd by hand), tables, the edge in the file
gn_test(test_interp_edge SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_interp_edge.c
        LIBS gn_interp gn_post TIMEOUT 300 LABELS interp)
# the fast anisotropic triangle path against the exact one it replaced (gn_ip_query_ref)
gn_test(test_interp_fastq SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_interp_fastq.c LIBS gn_interp
        TIMEOUT 300 LABELS interp)
# a mirror peak narrower than the detector's shadow: the donor search reads the other
# incidences from the lobe fits' threads (label tsan: run under ThreadSanitizer too)
gn_test(test_interp_shadow SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_interp_shadow.c LIBS gn_interp
        TIMEOUT 300 LABELS "interp;tsan")
