# exo-controller: the controller core of common/controller as a DDS service. The shell's named
# pieces (state watchdog, policy hand-over, loop timing) are a library of their own, unit-tested.
exo_library(exo_controller_shell SOURCES policy_handover.cpp LIBS exo_rt exo_learning)
target_include_directories(exo_controller_shell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# exo_allocation_counter replaces the process's allocation functions (--count-allocations).
exo_executable(exo-controller SOURCES main.cpp
  LIBS exo_controller exo_controller_shell exo_service exo_rt exo_realtime exo_allocation_counter
       exo_dds exo_idl)
