exo_test(test_gait_data SOURCES gait_data_test.cpp LIBS exo_gait LABELS unit)
exo_test(test_rhythmic_dmp SOURCES rhythmic_dmp_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_gait
  LABELS unit)
exo_test(test_gait_phase_classifier
  SOURCES gait_phase_classifier_test.cpp synthetic_gait_traces.cpp ${EXO_ALLOCATION_COUNTER}
  LIBS exo_gait LABELS unit)
# The command's source lives in sim/ (the lead wires it into exo-sim); it is tested here directly.
exo_test(test_gait_classify_command
  SOURCES gait_classify_command_test.cpp synthetic_gait_traces.cpp
    ${PROJECT_SOURCE_DIR}/sim/gait_classify_command.cpp
  LIBS exo_gait CLI11::CLI11 LABELS unit)
target_include_directories(test_gait_classify_command PRIVATE ${PROJECT_SOURCE_DIR}/sim)
exo_test(test_pilot_motion_predictor SOURCES pilot_motion_predictor_test.cpp LIBS exo_gait LABELS unit)
