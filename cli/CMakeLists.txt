add_executable(gonio main.c args.c cmd_import.c cmd_export.c cmd_runs.c cmd_sim.c cmd_sim_plan.c cmd_plan.c
               cmd_daemon.c cmd_fit.c cmd_eval.c cmd_normalise.c cmd_process.c
               input.c cmd_interp.c cmd_table.c cmd_replay.c cmd_serve.c
               cmd_report.c)
target_link_libraries(gonio PRIVATE gn_report gn_post gn_interp gn_export gn_fit gn_daemon gn_proto gn_sim gn_instrument gn_bsdf gn_drivers gn_store gn_pabopto gn_base
                      PkgConfig::JANSSON m)
