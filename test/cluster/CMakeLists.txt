# The simulated cluster end to end: seven real processes over real DDS and the loopback CAN bus,
# launched by deploy/exo-demo exactly as a user does. Label `cluster`; each test on its own domain.
exo_test(test_cluster
  SOURCES cluster_test.cpp
  LIBS exo_dds exo_idl exo_can exo_learning exo_sim_core nlohmann_json::nlohmann_json
  LABELS cluster
  TIMEOUT 600
  # The cluster tests start seven processes each: never run them next to another test.
  RUN_SERIAL
  # Needs root and veth: a test of its own, so that its skip elsewhere hides no other case.
  SKIPPABLE Cluster.LearnerInAnotherNetworkNamespaceStillLearns)
foreach(exe exo-gateway exo-estimator exo-gait exo-controller exo-learner exo-monitor exo-sim-nodes exo-sim)
  add_dependencies(test_cluster ${exe})
endforeach()
