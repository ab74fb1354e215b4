exo_test(test_controller_core
  SOURCES controller_core_test.cpp safety_supervisor_test.cpp ${EXO_ALLOCATION_COUNTER}
  LIBS exo_controller)
# Not a test: the 1 kHz step of the controller core, HUALEX and 1-DOF (deploy/exo bench).
exo_benchmark(bench_controller SOURCES controller_benchmark.cpp
  LIBS exo_controller benchmark::benchmark)
