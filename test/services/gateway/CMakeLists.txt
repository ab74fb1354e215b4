# exo-gateway: the pure core (unit), the core with the emulated nodes in memory (unit), and the
# two executables as child processes over DDS and the UDP CAN bus (dds).
exo_test(test_gateway_core SOURCES gateway_core_test.cpp LIBS exo_gateway_core LABELS unit TIMEOUT 30)
if(TARGET exo_sim_nodes)
  exo_test(test_gateway_with_nodes SOURCES gateway_with_nodes_test.cpp
           LIBS exo_gateway_core exo_sim_nodes LABELS unit TIMEOUT 30)
endif()
if(TARGET exo-gateway AND TARGET exo-sim-nodes)
  # The two runs skip their last check where can-utils' log2asc is missing: tests of their own.
  exo_test(test_gateway_cluster SOURCES gateway_cluster_test.cpp
           LIBS exo_dds exo_idl exo_can LABELS dds TIMEOUT 60
           SKIPPABLE GatewayCluster.LockstepSampleFlowAndRecording GatewayCluster.RealtimeSampleFlow)
  exo_test_properties(test_gateway_cluster RESOURCE_LOCK gateway_cluster)
  target_compile_definitions(test_gateway_cluster PRIVATE
    EXO_GATEWAY_BINARY="$<TARGET_FILE:exo-gateway>"
    EXO_SIM_NODES_BINARY="$<TARGET_FILE:exo-sim-nodes>")
  add_dependencies(test_gateway_cluster exo-gateway exo-sim-nodes)
endif()
