// The injector on a synthetic 1 kHz feedback stream of 4 nodes: each fault does what it says and
// the receivers' FrameDecoder rejects the result for the matching reason, the RNG is seeded, and
// nothing happens outside the fault window.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "can/frame_decoder.hpp"
#include "can/protocol.hpp"
#include "can_fault/can_fault_injector.hpp"

namespace exo::sim {
namespace {

constexpr std::uint64_t kMs = 1'000'000;

// Feeds `samples` 1 kHz cycles of feedback from 4 nodes through the injector into a decoder.
struct InjectedStream {
  CanFaultInjector injector;
  can::FrameDecoder decoder;
  std::vector<can_frame> out;
  InjectedStream(const CanFaultConfig& config, std::uint64_t seed = 3) : injector(config, seed) {}
  void feed(int samples) {
    for (int k = 0; k < samples; ++k) {
      const std::uint64_t now = static_cast<std::uint64_t>(k) * kMs;
      for (std::uint8_t node = 0; node < 4; ++node) {
        can::JointFeedback fb;
        fb.node = node;
        fb.encoder_ticks = 1000U + static_cast<std::uint32_t>(k);
        fb.status = can::NodeStatus::kActive;
        fb.counter = static_cast<std::uint8_t>(k & 15);
        can_frame frame{};
        ASSERT_EQ(can::encode(fb, frame), can::EncodeStatus::kOk);
        injector.on_frame(frame, now);
      }
      injector.poll(now);
      drain(now);
    }
    drain(static_cast<std::uint64_t>(samples + 1000) * kMs);
  }
  void drain(std::uint64_t now) {
    can_frame frame{};
    while (injector.take_due(frame, now)) {
      out.push_back(frame);
      can::DecodedFrame decoded;
      (void)decoder.decode(frame, decoded);
    }
  }
};

TEST(CanFaultInjector, WithoutFaultsEveryFrameGoesThroughInOrder) {
  InjectedStream run({});
  run.feed(100);
  EXPECT_EQ(run.out.size(), 400U);
  EXPECT_EQ(run.decoder.accepted(), 400U);
  EXPECT_EQ(run.injector.statistics().frames_out, 400U);
}

TEST(CanFaultInjector, DropsAboutThePercentageAndTheSameSeedDropsTheSame) {
  CanFaultConfig config;
  config.drop_percent = 10.0;
  InjectedStream a(config), b(config), c(config, 4);
  a.feed(2500);
  b.feed(2500);
  c.feed(2500);
  const auto dropped = a.injector.statistics().dropped;
  EXPECT_NEAR(static_cast<double>(dropped), 1000.0, 120.0);  // 10 % of 10000, ~4 sigma
  EXPECT_EQ(b.injector.statistics().dropped, dropped);
  EXPECT_NE(c.injector.statistics().dropped, dropped);
  EXPECT_EQ(a.out.size(), 10000U - dropped);
  EXPECT_EQ(a.decoder.rejected_total(), 0U) << "a lost frame is a skip, not a rejection";
}

TEST(CanFaultInjector, EachBadFrameIsRejectedForItsReason) {
  struct Case {
    double CanFaultConfig::*percent;
    std::uint64_t CanFaultStatistics::*count;
    can::Rejection reason;
  };
  const Case cases[] = {
      {&CanFaultConfig::corrupt_percent, &CanFaultStatistics::corrupted, can::Rejection::kBadCrc},
      {&CanFaultConfig::wrong_dlc_percent, &CanFaultStatistics::wrong_dlc, can::Rejection::kWrongDlc},
      {&CanFaultConfig::duplicate_percent, &CanFaultStatistics::duplicated, can::Rejection::kRepeatedCounter},
      {&CanFaultConfig::reorder_percent, &CanFaultStatistics::reordered, can::Rejection::kStaleCounter},
      {&CanFaultConfig::stale_percent, &CanFaultStatistics::stale_injected, can::Rejection::kStaleCounter},
      {&CanFaultConfig::unknown_id_percent, &CanFaultStatistics::unknown_id_injected, can::Rejection::kUnknownId},
  };
  for (const Case& c : cases) {
    CanFaultConfig config;
    config.*c.percent = 5.0;
    InjectedStream run(config);
    run.feed(1000);
    const std::uint64_t injected = run.injector.statistics().*c.count;
    EXPECT_GT(injected, 100U);
    EXPECT_EQ(run.decoder.rejected(c.reason), injected) << can::to_string(c.reason);
    EXPECT_EQ(run.decoder.rejected_total(), injected) << can::to_string(c.reason);
  }
}

TEST(CanFaultInjector, DelayedFramesComeOutLateAndInOrder) {
  CanFaultConfig config;
  config.delay_percent = 100.0;
  config.delay_ms = 3.0;
  CanFaultInjector injector(config, 1);
  can::JointFeedback fb;
  can_frame frame{};
  for (std::uint8_t k = 0; k < 3; ++k) {
    fb.counter = k;
    ASSERT_EQ(can::encode(fb, frame), can::EncodeStatus::kOk);
    injector.on_frame(frame, k * kMs);
  }
  EXPECT_FALSE(injector.take_due(frame, 2 * kMs + kMs / 2));
  EXPECT_EQ(injector.next_due_ns(), 3 * kMs);
  ASSERT_TRUE(injector.take_due(frame, 4 * kMs));
  EXPECT_EQ(frame.data[1] & 0x0F, 0);
  ASSERT_TRUE(injector.take_due(frame, 4 * kMs));
  EXPECT_EQ(frame.data[1] & 0x0F, 1);
  EXPECT_FALSE(injector.take_due(frame, 4 * kMs));
}

TEST(CanFaultInjector, FramesAfterADelayWindowQueueBehindTheHeldOnes) {
  CanFaultConfig config;
  config.delay_percent = 100.0;
  config.delay_ms = 3.0;
  config.duration_s = 0.005;
  InjectedStream run(config);
  run.feed(20);
  EXPECT_EQ(run.out.size(), 80U);
  EXPECT_EQ(run.decoder.rejected_total(), 0U) << "the end of the window reordered frames";
}

TEST(CanFaultInjector, ASilentNodeLosesEveryFrameOfItsOwnOnlyInsideTheWindow) {
  CanFaultConfig config;
  config.silent_node = 2;
  config.start_s = 0.1;
  config.duration_s = 0.2;
  InjectedStream run(config);
  run.feed(500);
  EXPECT_EQ(run.injector.statistics().silenced, 200U);
  EXPECT_EQ(run.out.size(), 2000U - 200U);
  EXPECT_TRUE(is_frame_of_node(can::plantar_pressure_id(1), 3));
  EXPECT_FALSE(is_frame_of_node(can::plantar_pressure_id(1), 2));
  EXPECT_TRUE(is_frame_of_node(can::node_heartbeat_id(2), 2));
}

TEST(CanFaultInjector, ADroppedIdLosesEveryFrameOfThatIdOnlyInsideTheWindow) {
  CanFaultConfig config;
  config.drop_ids.set(can::joint_feedback_id(1));
  config.start_s = 0.1;
  config.duration_s = 0.2;
  InjectedStream run(config);
  run.feed(500);
  EXPECT_EQ(run.injector.statistics().id_dropped, 200U);
  EXPECT_EQ(run.injector.statistics().dropped, 0U);
  EXPECT_EQ(run.out.size(), 2000U - 200U);
  std::size_t of_node_1 = 0;
  for (const can_frame& f : run.out) of_node_1 += f.can_id == can::joint_feedback_id(1);
  EXPECT_EQ(of_node_1, 300U) << "only the window's frames of the id are lost";
  // Nothing else changed: at most the first frame of the id after the gap reads stale to a
  // decoder that never resets its stream (its 4-bit counter moved 201 steps).
  EXPECT_LE(run.decoder.rejected_total(), 1U);
  EXPECT_EQ(run.decoder.rejected_total(), run.decoder.rejected(can::Rejection::kStaleCounter));
}

TEST(CanFaultInjector, AFloodAddsFramesAtItsRateAllRejected) {
  CanFaultConfig config;
  config.flood_fps = 5000.0;
  InjectedStream run(config);
  run.feed(1000);  // 1 s
  EXPECT_NEAR(static_cast<double>(run.injector.statistics().flood_injected), 5000.0, 10.0);
  EXPECT_EQ(run.decoder.rejected(can::Rejection::kUnknownId), run.injector.statistics().flood_injected);
}

TEST(CanFaultInjector, BadConfigurationsNameTheValue) {
  CanFaultConfig config;
  config.drop_percent = 120.0;
  EXPECT_THROW(CanFaultInjector(config, 1), std::invalid_argument);
  config = {};
  config.delay_percent = 5.0;
  EXPECT_THROW(CanFaultInjector(config, 1), std::invalid_argument);
  config = {};
  config.silent_node = 4;
  EXPECT_THROW(CanFaultInjector(config, 1), std::invalid_argument);
  config = {};
  config.drop_ids.set(0x123);  // no frame of the protocol: nothing would be dropped
  try {
    CanFaultInjector injector(config, 1);
    ADD_FAILURE() << "a drop id outside the protocol was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0x123"), std::string::npos) << e.what();
  }
  config.drop_ids.reset(0x123);
  config.drop_ids.set(can::plantar_pressure_id(0));
  EXPECT_NO_THROW(CanFaultInjector(config, 1));
}

}  // namespace
}  // namespace exo::sim
