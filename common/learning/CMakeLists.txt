# Learners as pure cores (Eigen, and the joint order for the HUALEX preset's joint identity): MLP,
# DDPG actor-critic, tabular Q baseline, policy snapshots and convergence analysis.
exo_library(exo_learning
  SOURCES
    action_scaling.cpp
    ddpg_agent.cpp
    adam.cpp
    byte_codec.cpp
    convergence.cpp
    ddpg_losses.cpp
    discrete_q.cpp
    mlp.cpp
    policy_snapshot.cpp
    presets.cpp
    random.cpp
    replay_buffer.cpp
  LIBS Eigen3::Eigen exo_joints)
