# exo-gait: SensorFrame plantar pressures -> GaitPhase. The core is a library so the simulator
# and the tests run exactly what the service runs.
exo_library(exo_gait_core SOURCES gait_core.cpp LIBS exo_gait exo_can)
target_include_directories(exo_gait_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The shell (main.cpp, entry point gait_main) is a library for exo-gait and exo-chain.
exo_library(exo_gait_component SOURCES main.cpp
  LIBS exo_gait_core exo_service exo_rt exo_realtime exo_dds exo_idl)
target_include_directories(exo_gait_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
exo_executable(exo-gait SOURCES process_main.cpp LIBS exo_gait_component)
