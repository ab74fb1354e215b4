# exo_controller: the in-process learner (controller::DdpgRlAgent) the core is compared with.
exo_test(test_learner_core SOURCES learner_core_test.cpp LIBS exo_learner_core exo_controller)
