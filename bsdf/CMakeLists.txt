# bsdf — directions and frames, the Walter 2007 model family as a linear basis, albedo
# quadrature and visible-normal sampling; tensor trees, Klems, and LBNL/RADIANCE XML (libxml2).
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
  ttree_text.c
  ttree_sample.c
  ttree_master.c
  ttree_prune.c
  ttree_holdout.c
  ttree_build.c
  ttree_parse.c
  ttree_fmt.c
  ttree_many.c
  klems_basis.c
  klems_build.c
  bxml.c
  bxml_read.c
  bxml_write.c
  bxml_eval.c)
target_include_directories(gn_bsdf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(gn_bsdf PUBLIC gn_base Threads::Threads m PRIVATE PkgConfig::LIBXML2)
