# How skipped GoogleTest cases reach CTest (gtest_main.cpp, exo_ctest.cmake): a probe binary with
# one passing, one skipping and one failing case, run directly and through a small CTest project
# that registers it exactly as exo_test does; and every test of this build tree registered with
# the skip code and a timeout scaled for the tree (exo_test_timeout).
add_executable(exo_skip_probe skip_probe.cpp)
target_link_libraries(exo_skip_probe PRIVATE exo_gtest_main GTest::gtest)
exo_test(test_skip_reporting SOURCES skip_reporting_test.cpp LIBS nlohmann_json::nlohmann_json
         LABELS unit TIMEOUT 120)
add_dependencies(test_skip_reporting exo_skip_probe)
target_compile_definitions(test_skip_reporting PRIVATE
  EXO_SKIP_PROBE="$<TARGET_FILE:exo_skip_probe>"
  EXO_CMAKE_COMMAND="${CMAKE_COMMAND}" EXO_CTEST_COMMAND="${CMAKE_CTEST_COMMAND}"
  EXO_TEST_SKIP_CODE=${EXO_TEST_SKIP_CODE} EXO_TEST_TIME_SCALE=${EXO_TEST_TIME_SCALE})

# Child processes for the tests that run the services (service, fault and chain tests).
add_library(exo_test_child_process STATIC child_process.cpp)
target_include_directories(exo_test_child_process PUBLIC ${PROJECT_SOURCE_DIR}/test)
target_compile_options(exo_test_child_process PRIVATE ${EXO_WARNING_FLAGS})
