# The simulated cluster's 1 kHz chain as its cores in one process on a simulated clock
# (cluster_cores.hpp): stalls of a component reproduced deterministically (unit).
if(TARGET exo_sim_nodes)
  exo_test(test_cluster_cores SOURCES cluster_cores.cpp stall_test.cpp
           LIBS exo_gateway_core exo_estimator_core exo_gait_core exo_controller exo_sim_nodes
                exo_sim_core
           LABELS unit TIMEOUT 300)
endif()
