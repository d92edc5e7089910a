gn_test(test_store SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_store.c LIBS gn_store PkgConfig::SQLITE3)
gn_test(test_store_count SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_store_count.c LIBS gn_store PkgConfig::SQLITE3)
