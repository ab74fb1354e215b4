# Allocation checks: test/support/allocation_counter.cpp replaces operator new and malloc in the binaries that list it.
exo_test(test_learning_mlp SOURCES mlp_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_learning LABELS unit)
exo_test(test_learning_ddpg_agent SOURCES ddpg_agent_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_learning LABELS unit)
exo_test(test_learning_policy_snapshot SOURCES policy_snapshot_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_learning LABELS unit)
exo_test(test_learning_discrete_q SOURCES discrete_q_test.cpp ${EXO_ALLOCATION_COUNTER} LIBS exo_learning LABELS unit)
exo_test(test_learning_convergence SOURCES convergence_test.cpp LIBS exo_learning LABELS unit)
exo_test(test_learning_presets SOURCES presets_test.cpp LIBS exo_learning LABELS unit)

# Not tests: the cost of a DDPG update and of a policy evaluation (Google Benchmark), and the
# whole Table B1 experiment once (5 seeds x 4 columns x 4 rows, 60 s runs, plus the grid
# searches) with its wall and CPU time (usage: bench_table_b1 [--jobs N]).
exo_benchmark(bench_learning SOURCES learning_benchmark.cpp LIBS exo_learning benchmark::benchmark)
if(TARGET exo_sim_experiments)
  exo_benchmark(bench_table_b1 SOURCES table_b1_benchmark.cpp LIBS exo_sim_experiments)
endif()
