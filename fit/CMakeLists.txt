# fit/ — post stages. C11 for the stages; C++17 is enabled here and only here, for the
# Ceres bridge (lsq_ceres.cpp behind the extern "C" API of lsq.h).
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(Ceres 2.1 REQUIRED)
find_package(Threads REQUIRED)

# The bridge: one C++ TU, Ceres linked privately.
add_library(gn_lsq STATIC lsq_ceres.cpp)
# CXX is enabled in this directory only, so executables elsewhere link with the C driver:
# name the C++ runtime explicitly for them.
target_link_libraries(gn_lsq PRIVATE Ceres::ceres INTERFACE stdc++ m)

add_library(gn_fit STATIC
  data.c
  data_pab.c
  data_pab_many.c
  data_store.c
  weights.c
  kdtree.c
  synth.c
  design.c
  metric.c
  nnls.c
  project.c
  grid.c
  polish.c
  linalg.c
  flags.c
  walter.c
  naive.c
  json.c
  par.c)
target_include_directories(gn_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_fit PUBLIC gn_bsdf gn_base PRIVATE gn_lsq gn_pabopto gn_store
                      PkgConfig::JANSSON Threads::Threads m)

# A benchmark program on the fit module (bench/ calls this: one line there).
function(gn_fit_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gn_fit m)
endfunction()
