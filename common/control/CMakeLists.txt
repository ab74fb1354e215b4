# The control laws: sensitivity amplification (SAC), the auxiliary PD, the 1-DOF multi-controller
# and HUALEX's phase-switched one.
exo_library(exo_control
  SOURCES sensitivity_amplification_controller.cpp multi_controller.cpp hualex_controller.cpp
  LIBS exo_hualex exo_gait exo_joints)
