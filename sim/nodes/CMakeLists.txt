# exo-sim-nodes: the node controllers emulated on the CAN bus (plant + pilot), and log replay.
set(EXO_SIM_NODES_SOURCES one_dof_node_plant.cpp node_emulator.cpp node_plant_factory.cpp
    candump_replay.cpp)
exo_library(exo_sim_nodes SOURCES ${EXO_SIM_NODES_SOURCES} LIBS exo_sim_core exo_can)

exo_executable(exo-sim-nodes
  SOURCES main.cpp
  LIBS exo_sim_nodes exo_service exo_realtime exo_dds exo_idl exo_can)
