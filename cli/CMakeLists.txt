add_executable(gonio main.c args.c cmd_import.c cmd_export.c cmd_runs.c)
target_link_libraries(gonio PRIVATE gn_store gn_pabopto gn_base PkgConfig::JANSSON m)
