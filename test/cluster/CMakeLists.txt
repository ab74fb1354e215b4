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
# HUALEX demos of 60 s with the same seed (~2.3 min), labels cluster and learning, serial. Opt-in
# (-DEXO_HUALEX_CLUSTER_LEARNING_TEST=ON): it failed about one run in three with the preset before
# 2026-12-24; with the preset of 2026-12-24 (P <= 100, reward x10) it passed 5 runs in a row and
# was made default, then failed the 7th (a fresh-clone CI run, 2026-12-24 night: the learning
# run's second half 12.31 N m against the frozen run's 11.98; nMSE still better). A test that
# fails one run in several cannot gate CI (README, "HUALEX learning on the cluster"). Not in the
# sanitizer trees: its claim is about what the learner learns at its real update rate, which ASan
# and TSan slow several times (the chain itself runs under ASan in test_cluster).
option(EXO_HUALEX_CLUSTER_LEARNING_TEST "register test_cluster_hualex_learning (not in sanitizer trees)" OFF)
if(EXO_HUALEX_CLUSTER_LEARNING_TEST AND NOT EXO_SANITIZE)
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
