# Sourced by the shell tests (test/deploy/*_test.sh, test/services/monitor/*_test.sh):
#   skip REASON     the test cannot run here: prints the reason, exit 77 (CTest's skip code:
#                   SKIP_RETURN_CODE 77, shown as skipped, never as passed)
#   fail REASON     an assertion failed: the reason on stderr, exit 1
#   scaled SECONDS  a bound on how long something may take to happen, for this build tree:
#                   SECONDS times EXO_TEST_TIME_SCALE (CTest sets it: 4 in the sanitizer trees,
#                   exo_test_timeout() in test/support/exo_ctest.cmake; 1 when unset). Only
#                   waits scale, never what a test asserts.
skip() {
  echo "SKIPPED: $*"
  exit 77
}
fail() {
  echo "FAILED: $*" >&2
  exit 1
}
scaled() {
  echo $(($1 * ${EXO_TEST_TIME_SCALE:-1}))
}
