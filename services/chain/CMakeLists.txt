# exo-chain: gateway, estimator, gait and controller as components of one process (each on its
# own thread, with its own participant), running the same entry points as their executables.
exo_library(exo_chain SOURCES chain_arguments.cpp component_runner.cpp LIBS exo_service Threads::Threads)
target_include_directories(exo_chain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
exo_executable(exo-chain SOURCES main.cpp
  LIBS exo_chain exo_gateway_component exo_estimator_component exo_gait_component
       exo_controller_component)
