exo_library(exo_controller_core
  SOURCES controller_core.cpp rig_joint_controller.cpp hualex_joint_controller.cpp law_factory.cpp
  LIBS exo_control exo_learning exo_sim_core exo_rt)
target_include_directories(exo_controller_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The DDS shell's named pieces (state watchdog, policy hand-over, loop timing), unit-tested apart.
exo_library(exo_controller_shell SOURCES policy_handover.cpp LIBS exo_rt exo_learning)
target_include_directories(exo_controller_shell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
exo_executable(exo-controller SOURCES main.cpp
  LIBS exo_controller_core exo_controller_shell exo_sim_experiments exo_service exo_rt exo_dds exo_idl)
