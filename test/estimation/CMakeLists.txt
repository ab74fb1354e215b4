# The allocation counter replaces the global allocation functions: the 1 kHz step is checked.
exo_test(test_joint_state_estimator SOURCES joint_state_estimator_test.cpp ${EXO_ALLOCATION_COUNTER}
         LIBS exo_estimation)
