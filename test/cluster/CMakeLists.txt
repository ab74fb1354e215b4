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

# Learning on the demo's default path against its frozen-actor control run (issue 12, item 2): two
# HUALEX demos of 60 s with the same seed (~2.3 min), labels cluster and learning, serial. With the
# gateway's sample index fixed (the reward is the truth's again) it passed on seed 1, but by 0.2 % in
# nMSE, and 2 of 6 measured runs latched the controller's velocity fault after a machine stall
# (README, "HUALEX learning on the cluster"; that fault is fixed since: "The velocity fault after a
# stall"): not reliable, so it is kept out of the default set until the lead decides;
# -DEXO_HUALEX_CLUSTER_LEARNING_TEST=ON builds and registers it.
option(EXO_HUALEX_CLUSTER_LEARNING_TEST "register test_cluster_hualex_learning (not reliable yet)" OFF)
if(EXO_HUALEX_CLUSTER_LEARNING_TEST)
  exo_test(test_cluster_hualex_learning
    SOURCES hualex_learning_cluster_test.cpp
    LIBS nlohmann_json::nlohmann_json
    LABELS cluster learning
    TIMEOUT 600
    RUN_SERIAL)
  foreach(exe exo-gateway exo-estimator exo-gait exo-controller exo-learner exo-monitor exo-sim-nodes)
    add_dependencies(test_cluster_hualex_learning ${exe})
  endforeach()
endif()
