# interp/ — Ward, Kurt & Bonneel 2014 interpolation: per-incidence lobe fits, spherical
# Delaunay mesh of the incident directions, exact transport plans, displacement
# interpolation, the gn_bsdf_src view and the binary file. C11 + pthreads + libm.
find_package(Threads REQUIRED)
add_library(gn_interp STATIC
  build.c
  lobes.c
  lbucket.c
  hole.c
  peakfit.c
  mesh.c
  plan.c
  query.c
  src.c
  io.c)
target_include_directories(gn_interp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_interp PUBLIC gn_fit gn_bsdf gn_base Threads::Threads m)
