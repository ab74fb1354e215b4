# Gait: normative gait data, rhythmic DMPs fitted by LWR, pilot gait patterns, gait phase
# classification from plantar pressure, the terrains, the pilot-motion prediction for the PD.
exo_library(exo_gait
  SOURCES
    gait_data.cpp
    rhythmic_dmp.cpp
    gait_pattern_generator.cpp
    gait_phase_classifier.cpp
    pilot_motion_predictor.cpp
    terrain.cpp)
