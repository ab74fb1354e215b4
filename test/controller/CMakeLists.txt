exo_test(test_controller_core
  SOURCES controller_core_test.cpp ${EXO_ALLOCATION_COUNTER}
  LIBS exo_controller)
