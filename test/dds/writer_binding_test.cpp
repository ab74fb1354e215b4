// WriterBinding: one writer bound, others foreign until the bound one is gone.
#include "dds/writer_binding.hpp"

#include <gtest/gtest.h>

namespace exo::dds {
namespace {

WriterId id(std::uint8_t n) {
  WriterId w{};
  w[0] = n;
  w[15] = static_cast<std::uint8_t>(0xC0 | n);
  return w;
}

using Verdict = WriterBinding::Verdict;
auto present = [](const WriterId&) { return WriterPresence::kPresent; };
auto gone = [](const WriterId&) { return WriterPresence::kGone; };
auto unknown = [](const WriterId&) { return WriterPresence::kUnknown; };

TEST(WriterBinding, FirstWriterIsBoundOthersAreForeignAndReportedOnce) {
  WriterBinding binding;
  EXPECT_FALSE(binding.bound());
  EXPECT_EQ(binding.check(id(1), present), Verdict::kBound);
  EXPECT_EQ(binding.check(id(1), present), Verdict::kAccepted);
  EXPECT_EQ(binding.check(id(2), present), Verdict::kForeignFirst);
  EXPECT_EQ(binding.check(id(2), present), Verdict::kForeign);
  EXPECT_EQ(binding.check(id(3), unknown), Verdict::kForeignFirst) << "unknown counts as present";
  EXPECT_EQ(binding.check(id(1), gone), Verdict::kAccepted) << "presence is asked for others only";
  EXPECT_EQ(binding.bound_writer(), id(1));
  EXPECT_EQ(binding.accepted_samples(), 3U);
  EXPECT_EQ(binding.rejected_samples(), 3U);
  EXPECT_EQ(binding.foreign_writers(), 2U);
  EXPECT_FALSE(WriterBinding::accepted(Verdict::kForeign));
  EXPECT_FALSE(WriterBinding::accepted(Verdict::kForeignFirst));
  EXPECT_TRUE(WriterBinding::accepted(Verdict::kRebound));
}

TEST(WriterBinding, RebindsOnlyWhenTheBoundWriterIsGone) {
  WriterBinding binding;
  binding.check(id(1), present);
  EXPECT_EQ(binding.check(id(2), present), Verdict::kForeignFirst);
  // The controller restarted: its old writer is gone, the new one is bound on its first sample.
  EXPECT_EQ(binding.check(id(4), gone), Verdict::kRebound);
  EXPECT_EQ(binding.bound_writer(), id(4));
  EXPECT_EQ(binding.rebinds(), 1U);
  EXPECT_EQ(binding.check(id(1), present), Verdict::kForeignFirst) << "the old writer is foreign now";
  EXPECT_EQ(binding.check(id(2), present), Verdict::kForeign) << "still remembered";
}

TEST(WriterBinding, ManyForeignWritersAreCountedWithoutGrowing) {
  WriterBinding binding;
  binding.check(id(0), present);
  for (std::uint8_t n = 1; n <= 40; ++n) {
    EXPECT_EQ(binding.check(id(n), present), Verdict::kForeignFirst);
  }
  EXPECT_EQ(binding.foreign_writers(), 40U);
  EXPECT_EQ(binding.check(id(1), present), Verdict::kForeign) << "within the remembered ones";
  EXPECT_EQ(binding.rejected_samples(), 41U);
  EXPECT_EQ(binding.bound_writer(), id(0));
}

}  // namespace
}  // namespace exo::dds
