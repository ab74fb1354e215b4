# The Table B1 experiment end to end (sim/table_b1.cpp with the learners of common/learning).
if(TARGET exo_sim_experiments)
  exo_test(test_experiments_table_b1
    SOURCES table_b1_test.cpp
    LIBS exo_sim_experiments
    LABELS unit)
endif()

# The adaptation experiment on short walks: JSON shape and the invariants of its design.
if(TARGET exo_sim_experiments)
  exo_test(test_experiments_adaptation
    SOURCES adaptation_test.cpp
    LIBS exo_sim_experiments nlohmann_json::nlohmann_json
    LABELS unit)
endif()
