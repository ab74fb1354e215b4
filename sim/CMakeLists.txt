# Simulator: plants, pilots, node-controller emulation, the in-process runner and exo-sim. It
# composes the production cores of common/ (the controller core above all); it adds only what a
# simulation needs: plants, pilots, scoring, experiments.
exo_library(exo_sim_core
  SOURCES pilot_motion.cpp one_dof_simulation.cpp
    hualex_pilot.cpp hualex_plant.cpp hualex_simulation.cpp nodes/hualex_node_plant.cpp
  LIBS exo_rig exo_estimation exo_controller exo_metrics exo_hualex exo_gait exo_learning exo_can)
target_include_directories(exo_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The experiments (Table B1, adaptation; learners as the core's embedded agents) and their figures.
exo_library(exo_sim_experiments
  SOURCES table_b1.cpp adaptation_experiment.cpp progress_reporter.cpp
  LIBS exo_sim_core exo_plot exo_learning nlohmann_json::nlohmann_json)

file(GLOB EXO_SIM_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
exo_executable(exo-sim
  SOURCES main.cpp one_dof_plots.cpp hualex_plots.cpp ${EXO_SIM_COMMANDS}
  LIBS exo_sim_experiments exo_io CLI11::CLI11 nlohmann_json::nlohmann_json)
add_subdirectory(nodes)
add_subdirectory(can_fault)
