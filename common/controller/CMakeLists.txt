# exo_controller: the control stack one level above the laws, shared by the controller service and
# the simulator: the plants' control laws, their factory, the controller core (RL step, reward,
# transitions, fallback to default gains, the safety supervisor and the stability check) and the RL agents it can drive.
exo_library(exo_controller
  SOURCES
    controller_core.cpp
    default_gains.cpp
    embedded_agents.cpp
    hualex_joint_controller.cpp
    law_factory.cpp
    rig_joint_controller.cpp
    safety_supervisor.cpp
    snapshot_policy_agent.cpp
    stability_margin.cpp
  LIBS exo_control exo_rig exo_gait exo_hualex exo_learning)
