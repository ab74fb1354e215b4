# HUALEX exoskeleton model: URDF loading, pilots, planar leg dynamics (swing / stance chains), the
# model and gait-data assets and where the deploy folder is.
exo_library(exo_hualex
  SOURCES
    assets.cpp
    exo_model.cpp
    hydraulic_actuator.cpp
    leg_dynamics.cpp
    pilot.cpp
    pilot_scaling.cpp
    planar_chain.cpp
    urdf_loader.cpp
  LIBS
    Eigen3::Eigen
    urdfdom::urdfdom_model
    exo_gait)
