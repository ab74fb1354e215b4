# libFuzzer targets (README, "Fuzzing"): the CAN frame decoder, the policy snapshot decoder and
# the configuration parser, each with a seed corpus in corpus/<target>. In a tree configured with
# -DEXO_BUILD_FUZZERS=ON (clang) they are the fuzz_* programs; in the normal tree, the smoke test
# builds such a tree in <build>/fuzz and runs every target for a bounded time (skipped, with the
# reason, where clang or libFuzzer is missing).
if(EXO_BUILD_FUZZERS)
  foreach(target can_frame policy_snapshot config)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_compile_options(fuzz_${target} PRIVATE ${EXO_WARNING_FLAGS})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
  target_link_libraries(fuzz_can_frame PRIVATE exo_can)
  target_link_libraries(fuzz_policy_snapshot PRIVATE exo_learning)
  target_link_libraries(fuzz_config PRIVATE exo_service)
else()
  add_test(NAME test_fuzz_smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzers ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/fuzz)
  # 77: clang++ or libFuzzer missing (the reason is printed). Run alone: it builds a tree.
  set_tests_properties(test_fuzz_smoke PROPERTIES LABELS fuzz SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  exo_test_timeout(2400 test_fuzz_smoke)
endif()
