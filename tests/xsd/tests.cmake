# LBNL XML against the official LBNL BSDF schema, with xmllint (issue 12 §5). The schema
# may not be copied into this repository (../shared/data/README.md), and the suite reads
# nothing outside it, so this test is registered only when the schema's path is given:
#   cmake -DGN_LBNL_XSD=/path/to/BSDF-v1.7.7.xsd …  (then ctest -R test_xsd)
set(GN_LBNL_XSD "" CACHE FILEPATH "the LBNL BSDF XML schema 1.7.7 (test_xsd; empty: none)")
if(GN_LBNL_XSD AND EXISTS "${GN_LBNL_XSD}")
  get_filename_component(GN_LBNL_XSD_DIR "${GN_LBNL_XSD}" DIRECTORY)
  gn_test(test_xsd SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_xsd.c LIBS gn_bsdf TIMEOUT 300
          LABELS bxml)
  target_compile_definitions(test_xsd PRIVATE GN_XSD="${GN_LBNL_XSD}"
                             GN_XSD_DIR="${GN_LBNL_XSD_DIR}")
elseif(GN_LBNL_XSD)
  message(FATAL_ERROR "GN_LBNL_XSD: no file at ${GN_LBNL_XSD}")
endif()
