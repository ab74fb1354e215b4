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
  SKIPPABLE Cluster.LearnerInAnotherNetworkNamespaceStillUpdatesThePolicy)
foreach(exe exo-gateway exo-estimator exo-gait exo-controller exo-learner exo-monitor exo-sim-nodes exo-sim)
  add_dependencies(test_cluster ${exe})
endforeach()

# Learning on the demo's default path against its frozen-actor control run (issue 12, item 2): two
# HUALEX demos of 120 s with the same seed (~4.5 min), labels cluster and learning, serial.
# Opt-in (-DEXO_HUALEX_CLUSTER_LEARNING_TEST=ON). With 60 s runs it failed about one run in three
# with the preset before 2026-12-24 and one in seven with the preset of 2026-12-24 (the margin over
# 30-60 s was 0.4-1 N m and was lost once). With 120 s runs (2026-12-25) 8 of 9 pairs won (seed 1
# 4 of 4 by 0.8-1.1 N m, seeds 2-5 once each), but one of seed 2's two lost: its learner dropped
# the hips' alpha from 8 to 6 for ~10 s at 62-72 s and the hips' torque rose to 30-40 N m (README,
# "HUALEX learning on the cluster", "Longer runs"). A test that fails about one run in eight does
# not gate CI. Not in the sanitizer trees: its claim is about what the learner learns at its
# real update rate, which ASan and TSan slow several times (the chain itself runs under ASan in
# test_cluster).
option(EXO_HUALEX_CLUSTER_LEARNING_TEST "register test_cluster_hualex_learning (not in sanitizer trees)" OFF)
if(EXO_HUALEX_CLUSTER_LEARNING_TEST AND NOT EXO_SANITIZE)
  exo_test(test_cluster_hualex_learning
    SOURCES hualex_learning_cluster_test.cpp
    LIBS nlohmann_json::nlohmann_json
    LABELS cluster learning
    TIMEOUT 900
    RUN_SERIAL)
  foreach(exe exo-gateway exo-estimator exo-gait exo-controller exo-learner exo-monitor exo-sim-nodes)
    add_dependencies(test_cluster_hualex_learning ${exe})
  endforeach()
endif()
