# bsdf — directions and frames, the Walter 2007 model family as a linear basis,
# albedo quadrature and visible-normal sampling. Pure C + libm.
add_library(gn_bsdf STATIC
  dir.c
  ggx.c
  lobe_refl.c
  lobe_walter.c
  lobe_cal.c
  basis.c
  params.c
  albedo.c
  sample.c
  src_walter.c
  sc.c
  ttree.c
  ttree_text.c)
target_include_directories(gn_bsdf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_bsdf PUBLIC gn_base m)
