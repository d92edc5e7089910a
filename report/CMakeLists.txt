# report/ — `gonio report`: the error-against-run-time report of a processed run (Table 1,
# false-colour hemispheres, curves, trade-off plots, a window render), drawn with cairo.
pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig) # only to free its caches at exit
add_library(gn_report STATIC report.c table.c page.c b64.c plot.c colour.c hemi.c incident.c
            albedo.c tradeoff.c render.c acq.c)
target_include_directories(gn_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_report PUBLIC gn_daemon gn_post gn_interp gn_fit gn_bsdf gn_store gn_base
                      PkgConfig::CAIRO PRIVATE PkgConfig::FONTCONFIG PkgConfig::JANSSON m)
