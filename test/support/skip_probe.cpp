// Not a test: the GoogleTest binary test_skip_reporting runs with filters to see what the shared
// main (gtest_main.cpp) and CTest make of a pass, a skip and a failure.
#include <gtest/gtest.h>

TEST(Probe, Passes) { EXPECT_EQ(1 + 1, 2); }

TEST(Probe, Skips) { GTEST_SKIP() << "probe tool not installed"; }

TEST(Probe, Fails) { ADD_FAILURE() << "probe failure"; }
