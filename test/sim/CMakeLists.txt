exo_test(test_one_dof_simulation SOURCES one_dof_simulation_test.cpp pilot_motion_test.cpp LIBS exo_sim_core)
if(TARGET exo-sim)
  exo_test(test_exo_sim_cli SOURCES exo_sim_cli_test.cpp LIBS nlohmann_json::nlohmann_json exo_plot)
  target_compile_definitions(test_exo_sim_cli PRIVATE EXO_SIM_BINARY="$<TARGET_FILE:exo-sim>")
  add_dependencies(test_exo_sim_cli exo-sim)
endif()
if(TARGET exo-sim AND TARGET exo_sim_experiments)
  # Progress of the long experiments: on stderr only, stdout stays the JSON or the table; one
  # table-b1 and one table-c1 run with --jobs 2, the parallel runs the TSan tree checks (label
  # threaded). Timeouts x4 under the sanitizers.
  exo_test(test_exo_sim_progress SOURCES experiment_progress_test.cpp
           LIBS exo_sim_experiments nlohmann_json::nlohmann_json LABELS unit threaded TIMEOUT 240)
  target_compile_definitions(test_exo_sim_progress PRIVATE EXO_SIM_BINARY="$<TARGET_FILE:exo-sim>")
  add_dependencies(test_exo_sim_progress exo-sim)
  # table-c1's options over five more whole tables (--seeds 2, three layouts, --learner-set):
  # not threaded, the same parallel runs as above (before 2026-12-25 in test_exo_sim_progress, which
  # then took 520 s of the TSan tree's ~13 min and 550 s under ASan, 775 s with nothing beside it).
  exo_test(test_exo_sim_table_c1_options SOURCES table_c1_options_test.cpp
           LIBS nlohmann_json::nlohmann_json LABELS unit TIMEOUT 360)
  target_compile_definitions(test_exo_sim_table_c1_options PRIVATE EXO_SIM_BINARY="$<TARGET_FILE:exo-sim>")
  add_dependencies(test_exo_sim_table_c1_options exo-sim)
endif()
