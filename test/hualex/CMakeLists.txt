exo_test(test_hualex_urdf SOURCES urdf_model_test.cpp LIBS exo_hualex LABELS unit
         SKIPPABLE HualexUrdf.CheckUrdfAcceptsTheModel HualexUrdf.CheckUrdfRejectsABrokenCopy)
exo_test(test_hualex_pilot SOURCES pilot_test.cpp LIBS exo_hualex LABELS unit)
exo_test(test_hualex_actuator SOURCES hydraulic_actuator_test.cpp LIBS exo_hualex LABELS unit)
exo_test(test_hualex_dynamics SOURCES leg_dynamics_test.cpp reference_leg.cpp
  LIBS exo_hualex urdfdom::urdfdom_model LABELS unit)
# Its own binary: it replaces the global operator new with a counting one.
exo_test(test_hualex_allocation SOURCES allocation_test.cpp ${EXO_ALLOCATION_COUNTER}
  LIBS exo_hualex LABELS unit)
# Not a test: swing/stance leg dynamics and the plant's RK4 step (deploy/exo bench).
exo_benchmark(bench_hualex SOURCES hualex_benchmark.cpp LIBS exo_hualex benchmark::benchmark)
