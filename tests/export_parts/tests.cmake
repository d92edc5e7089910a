# export_parts: the Walter exports hold only the wanted components (issue 12 §2) — every
# target's output parsed with its format's reader (libxml2, jansson, a .rad/.cal/.pbrt
# tokenizer here) and the glTF files through the Khronos validator (node + tools/gltf) —
# and the RADIANCE tree's budget met, or missed with the line that says so.
gn_test(test_export_parts SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_export_parts.c
        LIBS gn_export PkgConfig::LIBXML2 PkgConfig::JANSSON TIMEOUT 600 LABELS export)
