# Allocation checks: test/support/allocation_counter.cpp replaces operator new and malloc in the binaries that list it.
exo_test(test_learning_mlp SOURCES mlp_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_learning LABELS unit)
exo_test(test_learning_ddpg_agent SOURCES ddpg_agent_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_learning LABELS unit)
exo_test(test_learning_policy_snapshot SOURCES policy_snapshot_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_learning LABELS unit)
exo_test(test_learning_discrete_q SOURCES discrete_q_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_learning LABELS unit)
exo_test(test_learning_convergence SOURCES convergence_test.cpp LIBS exo_learning LABELS unit)

# Not a test: prints the cost of a DDPG update and of a policy evaluation.
if(EXO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_learning learning_benchmark.cpp)
  target_compile_options(bench_learning PRIVATE ${EXO_WARNING_FLAGS})
  target_link_libraries(bench_learning PRIVATE exo_learning benchmark::benchmark)
endif()

# Not a test: runs the whole Table B1 experiment once (5 seeds x 4 columns x 4 rows, 60 s runs,
# plus the grid searches) and prints its wall and CPU time. Usage: bench_table_b1 [--jobs N].
if(EXO_BUILD_BENCHMARKS AND TARGET exo_sim_experiments)
  add_executable(bench_table_b1 table_b1_benchmark.cpp)
  target_compile_options(bench_table_b1 PRIVATE ${EXO_WARNING_FLAGS})
  target_link_libraries(bench_table_b1 PRIVATE exo_sim_experiments)
endif()
