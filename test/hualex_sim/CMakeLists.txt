exo_test(test_hualex_sim SOURCES hualex_plant_test.cpp hualex_simulation_test.cpp LIBS exo_sim_core LABELS unit)
# Its own binary: it replaces the global operator new with a counting one.
exo_test(test_hualex_controller SOURCES hualex_controller_test.cpp ${EXO_ALLOCATION_COUNTER}
  LIBS exo_control exo_hualex LABELS unit)
# Six 60 s HUALEX runs (three seeds, learning and frozen) in six threads: ~2 min on two cores.
exo_test(test_hualex_learning SOURCES hualex_learning_test.cpp LIBS exo_sim_core LABELS unit TIMEOUT 900)
