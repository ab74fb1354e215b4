# The controller shell's named pieces (services/controller): state watchdog, policy hand-over,
# loop timing. The core is tested in test/controller.
exo_test(test_controller_shell SOURCES shell_pieces_test.cpp LIBS exo_controller_shell LABELS unit rt threaded)
