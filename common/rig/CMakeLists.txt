# The 1-DOF rig: its plant model and its reference motion.
exo_library(exo_rig SOURCES one_dof_plant.cpp reference_motion.cpp)
