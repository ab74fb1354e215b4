# exo-estimator: SensorFrame -> JointState. The core is a library so the simulator and the tests
# run exactly what the service runs.
exo_library(exo_estimator_core SOURCES estimator_core.cpp walking_speed_estimator.cpp
  LIBS exo_estimation exo_can)
target_include_directories(exo_estimator_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The shell (main.cpp, entry point estimator_main) is a library for exo-estimator and exo-chain.
exo_library(exo_estimator_component SOURCES main.cpp
  LIBS exo_estimator_core exo_service exo_rt exo_realtime exo_dds exo_idl)
target_include_directories(exo_estimator_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
exo_executable(exo-estimator SOURCES process_main.cpp LIBS exo_estimator_component)
