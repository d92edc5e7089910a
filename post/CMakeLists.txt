# post/ — the post-capture chain: normalisation (raw capture → BSDF) and the stage runner
# behind `gonio process` (artifacts, content hashes, skip unchanged).
add_library(gn_post STATIC series.c dark.c beam.c cal.c normalise.c hash.c stage_util.c
            stage_normalise.c stage_fit.c stage_export.c process.c
            repr.c heldout.c albedo_many.c team.c stage_interp.c stage_ttree.c srccache.c srccache2.c
            scene.c stage_scene.c)
target_include_directories(gn_post PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_post PUBLIC gn_interp gn_export gn_fit gn_bsdf gn_store gn_base PRIVATE PkgConfig::JANSSON m)
