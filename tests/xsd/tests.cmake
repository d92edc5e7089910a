# LBNL XML against the official LBNL BSDF schema, with xmllint (issue 12 §5). The schema
# may not be copied into this repository (../shared/data/README.md), so the test exists only
# where it lies beside the clone (as on CI); elsewhere it is not registered — not skipped.
set(GN_LBNL_XSD "${CMAKE_SOURCE_DIR}/../shared/data/xml/BSDF-v1.7.7.xsd"
    CACHE FILEPATH "the LBNL BSDF XML schema 1.7.7 (test_xsd)")
get_filename_component(GN_LBNL_XSD_DIR "${GN_LBNL_XSD}" DIRECTORY)
if(EXISTS "${GN_LBNL_XSD}")
  gn_test(test_xsd SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_xsd.c LIBS gn_bsdf TIMEOUT 300
          LABELS bxml)
  target_compile_definitions(test_xsd PRIVATE GN_XSD="${GN_LBNL_XSD}"
                             GN_XSD_DIR="${GN_LBNL_XSD_DIR}")
else()
  message(STATUS "test_xsd not registered: no LBNL schema at ${GN_LBNL_XSD}")
endif()
