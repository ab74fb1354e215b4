# exo_joints: HUALEX's joints as every message orders them (idl/common.idl) and the kind of each,
# one definition for the control laws, the learner's joint identity and the tools. No
# dependencies, so the learner (which links no control law) sees the same order.
exo_library(exo_joints SOURCES hualex_joints.cpp)
