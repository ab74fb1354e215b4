// The main() of every GoogleTest binary registered by exo_test (test/support/exo_ctest.cmake).
//
// GoogleTest exits 0 when a case calls GTEST_SKIP(), so CTest would count a test whose tool or
// privilege is missing as passed. This main keeps GoogleTest's verdict where it matters and adds
// one code CTest understands (SKIP_RETURN_CODE):
//   any case failed (or a failure outside a case)      -> GoogleTest's non-zero code: Failed
//   none failed, at least one skipped                  -> kSkipExitCode (77):         Skipped
//   the filter selected no case at all                 -> 1: a renamed case must not pass empty
//   otherwise                                          -> 0:                          Passed
// A failure therefore always wins over a skip (SKIP_REGULAR_EXPRESSION on "[  SKIPPED ]" would
// not: CTest 3.25 marks a binary that printed it as skipped even when it exited 1). Before
// exiting 77 it prints which cases skipped and why, so the CI log says what was not tested.
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#ifndef EXO_TEST_SKIP_CODE
#error "EXO_TEST_SKIP_CODE must be defined by the build (test/support/exo_ctest.cmake)"
#endif

namespace {

constexpr int kSkipExitCode = EXO_TEST_SKIP_CODE;

class SkipRecorder : public testing::EmptyTestEventListener {
 public:
  void OnTestEnd(const testing::TestInfo& info) override {
    const testing::TestResult& result = *info.result();
    if (!result.Skipped()) return;
    std::string reason;
    for (int i = 0; i < result.total_part_count(); ++i) {
      const testing::TestPartResult& part = result.GetTestPartResult(i);
      if (part.skipped() && part.message() != nullptr) reason += part.message();
    }
    skipped_.push_back(std::string(info.test_suite_name()) + "." + info.name() + ": " +
                       (reason.empty() ? "(no reason given)" : reason));
  }
  const std::vector<std::string>& skipped() const { return skipped_; }

 private:
  std::vector<std::string> skipped_;
};

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  auto* recorder = new SkipRecorder;  // owned by GoogleTest's listener list
  testing::UnitTest::GetInstance()->listeners().Append(recorder);
  const int code = RUN_ALL_TESTS();
  if (code != 0) return code;
  if (GTEST_FLAG_GET(list_tests)) return 0;
  const testing::UnitTest& unit = *testing::UnitTest::GetInstance();
  if (unit.test_to_run_count() == 0) {
    std::fprintf(stderr, "exo-test: the filter '%s' selected no test case\n",
                 GTEST_FLAG_GET(filter).c_str());
    return 1;
  }
  if (unit.skipped_test_count() == 0) return 0;
  std::printf("exo-test: %d of %d test cases skipped, none failed: exit %d (CTest: Skipped)\n",
              unit.skipped_test_count(), unit.test_to_run_count(), kSkipExitCode);
  for (const auto& line : recorder->skipped()) std::printf("exo-test: skipped %s\n", line.c_str());
  std::fflush(stdout);
  return kSkipExitCode;
}
