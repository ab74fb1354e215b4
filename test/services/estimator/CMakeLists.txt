# Paths use CMAKE_CURRENT_LIST_DIR so this file also works when included rather than added.
exo_test(test_estimator_core SOURCES ${CMAKE_CURRENT_LIST_DIR}/estimator_core_test.cpp
         LIBS exo_estimator_core LABELS unit TIMEOUT 30)
exo_test(test_estimator_service
         SOURCES ${CMAKE_CURRENT_LIST_DIR}/estimator_service_test.cpp
                 ${CMAKE_CURRENT_LIST_DIR}/service_test_support.cpp
         LIBS exo_dds exo_idl exo_test_child_process LABELS dds TIMEOUT 60)
add_dependencies(test_estimator_service exo-estimator)
target_compile_definitions(test_estimator_service PRIVATE
  EXO_ESTIMATOR_EXE="$<TARGET_FILE:exo-estimator>")
# Not a test: one estimator step (deploy/exo bench).
exo_benchmark(bench_estimator SOURCES ${CMAKE_CURRENT_LIST_DIR}/estimator_benchmark.cpp
  LIBS exo_estimator_core benchmark::benchmark)
