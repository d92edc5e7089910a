# export module tests: re-evaluation of each target's formulas against the fit, the files
# and names of every target, the RADIANCE tree read back, the glTF asset through the
# Khronos glTF-Validator (node + tools/gltf, npm ci by scripts/setup-deps).
gn_test(test_export_eval SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_export_eval.c
        LIBS gn_export TIMEOUT 300 LABELS export)
gn_test(test_export_files SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_export_files.c
        LIBS gn_export TIMEOUT 300 LABELS export)
# needs node and tools/gltf/node_modules (scripts/setup-deps runs npm ci): fails without them
gn_test(test_export_gltf SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_export_gltf.c
        LIBS gn_export TIMEOUT 300 LABELS export)
