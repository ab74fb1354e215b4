exo_test(test_one_dof_simulation SOURCES one_dof_simulation_test.cpp pilot_motion_test.cpp LIBS exo_sim_core)
if(TARGET exo-sim)
  exo_test(test_exo_sim_cli SOURCES exo_sim_cli_test.cpp LIBS nlohmann_json::nlohmann_json exo_plot)
  target_compile_definitions(test_exo_sim_cli PRIVATE EXO_SIM_BINARY="$<TARGET_FILE:exo-sim>")
  add_dependencies(test_exo_sim_cli exo-sim)
endif()
if(TARGET exo-sim AND TARGET exo_sim_experiments)
  # Progress of the long experiments: on stderr only, stdout stays the JSON or the table. 360 s
  # (x4 under the sanitizers): 68 s here, 775 s under ASan alone on 2 cores (2026-12-24, with the
  # --learner-set run; 518 s before it), near the 960 s that 240 gave.
  exo_test(test_exo_sim_progress SOURCES experiment_progress_test.cpp
           LIBS exo_sim_experiments nlohmann_json::nlohmann_json LABELS unit threaded TIMEOUT 360)
  target_compile_definitions(test_exo_sim_progress PRIVATE EXO_SIM_BINARY="$<TARGET_FILE:exo-sim>")
  add_dependencies(test_exo_sim_progress exo-sim)
endif()
