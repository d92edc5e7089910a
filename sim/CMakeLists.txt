# sim — the simulated instrument (DESIGN.md §4): world model on the injectable clock and
# the device-level sim drivers. One idea per file; reach.c (reachability) is shared with
# the scan planner (scan.c). Add the rig, sample and instrument files as they land.
add_library(gn_sim STATIC
  rng.c
  config.c
  config_load.c
  world.c
  truth.c
  traj.c
  motion.c
  collide.c
  reach.c
  scan.c
  scan_pattern.c
  lamp.c
  shutter.c
  signal.c
  fault.c
  options.c
  drv_axis.c
  drv_source.c
  drv_shutter.c
  drv_detector.c
  drv_monitor.c
  registry.c
  rig.c
  route.c
  measure.c
  sample.c
  wire.c)
find_package(Threads REQUIRED)
target_include_directories(gn_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_sim PUBLIC gn_drivers gn_bsdf gn_base PkgConfig::INIH Threads::Threads m)
