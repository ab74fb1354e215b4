# Paths use CMAKE_CURRENT_LIST_DIR so this file also works when included rather than added.
exo_test(test_gait_core SOURCES ${CMAKE_CURRENT_LIST_DIR}/gait_core_test.cpp
         LIBS exo_gait_core LABELS unit TIMEOUT 30)
exo_test(test_gait_service
         SOURCES ${CMAKE_CURRENT_LIST_DIR}/gait_service_test.cpp
                 ${CMAKE_CURRENT_LIST_DIR}/../estimator/service_test_support.cpp
         LIBS exo_dds exo_idl exo_test_child_process LABELS dds TIMEOUT 60)
add_dependencies(test_gait_service exo-gait)
target_include_directories(test_gait_service PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../estimator)
target_compile_definitions(test_gait_service PRIVATE EXO_GAIT_EXE="$<TARGET_FILE:exo-gait>")
# Not a test: one gait-classifier step (deploy/exo bench).
exo_benchmark(bench_gait SOURCES ${CMAKE_CURRENT_LIST_DIR}/gait_benchmark.cpp
  LIBS exo_gait_core benchmark::benchmark)
