# bsdf module tests: conventions, the long-double reference, energy/albedo, reciprocity,
# the WalterBSDF.cal variant, the sampler's chi-square test, and the mountain data sets.
foreach(t dir ref energy recip cal chi2 mountain)
  gn_test(test_bsdf_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_bsdf_${t}.c LIBS gn_bsdf
          TIMEOUT 120 LABELS bsdf)
endforeach()
