# exo-controller: the controller core of common/controller as a DDS service. The shell's named
# pieces (state watchdog, policy hand-over, loop timing) are a library of their own, unit-tested.
exo_library(exo_controller_shell SOURCES policy_handover.cpp LIBS exo_rt exo_learning)
target_include_directories(exo_controller_shell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The shell itself (main.cpp, entry point controller_main) is a library too: the exo-controller
# executable and the exo-chain container (services/chain) link the same object.
# exo_allocation_counter replaces the process's allocation functions (--count-allocations).
exo_library(exo_controller_component SOURCES main.cpp
  LIBS exo_controller exo_controller_shell exo_service exo_rt exo_realtime exo_allocation_counter
       exo_dds exo_idl)
target_include_directories(exo_controller_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
exo_executable(exo-controller SOURCES process_main.cpp LIBS exo_controller_component)
