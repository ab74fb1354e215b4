exo_test(test_controller_core
  SOURCES controller_core_test.cpp ${EXO_ALLOCATION_COUNTER}
  LIBS exo_controller_core)
exo_test(test_controller_shell SOURCES shell_pieces_test.cpp LIBS exo_controller_shell LABELS unit rt)
