# Sourced by the shell tests (test/deploy/*_test.sh, test/services/monitor/*_test.sh):
#   skip REASON   the test cannot run here: prints the reason, exit 77 (CTest's skip code:
#                 SKIP_RETURN_CODE 77, shown as skipped, never as passed)
#   fail REASON   an assertion failed: the reason on stderr, exit 1
skip() {
  echo "SKIPPED: $*"
  exit 77
}
fail() {
  echo "FAILED: $*" >&2
  exit 1
}
