gn_test(test_store SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_store.c LIBS gn_store PkgConfig::SQLITE3)
gn_test(test_store_count SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_store_count.c LIBS gn_store PkgConfig::SQLITE3)
# Refusals and edge paths with their messages (read-only, schema versions, failed
# migration, second writer, bad stream, early stops, UTF-8 cut).
gn_test(test_store_errors SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_store_errors.c LIBS gn_store
        PkgConfig::SQLITE3)
