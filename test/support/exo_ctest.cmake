# How GoogleTest binaries are registered with CTest, shared by the top-level exo_test() and by
# test_skip_reporting's small CTest project (which proves what CTest makes of the exit codes).
#
# A skip must show as skipped, never as passed, and never hide a failure. The binaries link
# test/support/gtest_main.cpp, which exits EXO_TEST_SKIP_CODE when a case skipped and none
# failed; every registered test has SKIP_RETURN_CODE set to it. Not SKIP_REGULAR_EXPRESSION:
# CTest 3.25 (Debian 12) marks a test whose output matches it as skipped even when it exited 1,
# so a binary with one failing and one skipped case would be hidden as skipped (checked by
# hand: sh -c "echo '[  SKIPPED ] A.b'; exit 1" is reported "Skipped"). Shell-script tests exit
# EXO_TEST_SKIP_CODE themselves when something they need is missing.
set(EXO_TEST_SKIP_CODE 77)

# How much longer a test may take in this tree: 1 in the plain tree; the sanitizer trees set it
# (CMakeLists.txt, EXO_SANITIZE) because the same work runs several times slower there.
if(NOT DEFINED EXO_TEST_TIME_SCALE)
  set(EXO_TEST_TIME_SCALE 1)
endif()

# exo_register_gtest(NAME COMMAND PROGRAM [ARGS...] [SKIPPABLE CASE...]): registers the binary
# as test NAME. A binary whose cases may skip (a tool or privilege missing) lists those cases,
# e.g. SKIPPABLE Suite.Case: each becomes a test of its own, NAME.Suite.Case, and NAME runs the
# others, so one skipped case does not turn the passes of the rest into a skipped binary.
function(exo_register_gtest name)
  cmake_parse_arguments(ARG "" "" "COMMAND;SKIPPABLE" ${ARGN})
  set(names ${name})
  if(ARG_SKIPPABLE)
    list(JOIN ARG_SKIPPABLE ":" excluded)
    add_test(NAME ${name} COMMAND ${ARG_COMMAND} --gtest_filter=-${excluded})
    foreach(case ${ARG_SKIPPABLE})
      add_test(NAME ${name}.${case} COMMAND ${ARG_COMMAND} --gtest_filter=${case})
      list(APPEND names ${name}.${case})
    endforeach()
  else()
    add_test(NAME ${name} COMMAND ${ARG_COMMAND})
  endif()
  set_tests_properties(${names} PROPERTIES SKIP_RETURN_CODE ${EXO_TEST_SKIP_CODE})
  set_property(GLOBAL PROPERTY EXO_CTEST_NAMES_${name} ${names})
endfunction()

# exo_test_properties(NAME PROP VALUE...): set_tests_properties on every CTest test of binary
# NAME (itself and its SKIPPABLE cases); single values only (a list would be split).
function(exo_test_properties name)
  get_property(names GLOBAL PROPERTY EXO_CTEST_NAMES_${name})
  if(NOT names)
    message(FATAL_ERROR "exo_test_properties: no test ${name} registered")
  endif()
  set_tests_properties(${names} PROPERTIES ${ARGN})
endfunction()

# exo_test_timeout(SECONDS TEST...): the tests' CTest TIMEOUT, SECONDS times EXO_TEST_TIME_SCALE,
# and EXO_TEST_TIME_SCALE in their environment, for the waits inside a test that bound how long
# something may take to happen (test/support/time_scale.hpp, shell_test_lib.sh). Only waits
# scale: what a test asserts stays the same in every tree. Every test of a tree gets its timeout
# here (test_skip_reporting checks it).
function(exo_test_timeout seconds)
  math(EXPR scaled "${seconds} * ${EXO_TEST_TIME_SCALE}")
  set_tests_properties(${ARGN} PROPERTIES TIMEOUT ${scaled})
  set_property(TEST ${ARGN} APPEND PROPERTY ENVIRONMENT EXO_TEST_TIME_SCALE=${EXO_TEST_TIME_SCALE})
endfunction()
