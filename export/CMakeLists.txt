# export/ — renderer exports of any representation (a Walter fit, a tensor-tree / Klems XML
# file): RADIANCE, Mitsuba 3, pbrt-v4, glTF 2.0. Depends on bsdf/ and on fit/'s result type.
add_library(gn_export STATIC
  export.c
  export_radiance.c
  export_radiance_tree.c
  export_xml.c
  export_mitsuba.c
  export_pbrt.c
  export_gltf.c)
target_include_directories(gn_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gn_export PUBLIC gn_fit gn_bsdf gn_base PRIVATE m)
