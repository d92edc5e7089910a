# bxml tests: the tensor-tree text parser, Klems bases and builder, BSDF XML read/write and
# RADIANCE's query semantics on files written in the styles of real ones, `gonio eval` on XML.
foreach(t parse klems read)
  gn_test(test_bxml_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_bxml_${t}.c LIBS gn_bsdf
          TIMEOUT 120 LABELS bxml)
endforeach()
gn_test(test_bxml_cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_bxml_cli.c TIMEOUT 120 LABELS bxml)
add_dependencies(test_bxml_cli gonio)
