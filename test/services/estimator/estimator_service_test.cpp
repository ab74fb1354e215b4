// exo-estimator as a child process on a private domain: the test writes SensorFrames and reads
// the JointStates it publishes; then SIGTERM must end it cleanly. Also --help and a bad config.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include "dds/reader.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "exo_msgs/jointPubSubTypes.h"
#include "exo_msgs/sensorsPubSubTypes.h"
#include "service_test_support.hpp"

namespace exo::service_test {
namespace {

using namespace std::chrono_literals;
using SensorFrameWriter = dds::Writer<exo::msg::SensorFrame, exo::msg::SensorFramePubSubType>;
using JointStateReader = dds::Reader<exo::msg::JointState, exo::msg::JointStatePubSubType>;

constexpr double kTicksPerRad = 524288.0 / 6.283185307179586;  // sensor_frame: 19-bit ticks

TEST(EstimatorService, HelpExitsZero) {
  std::string err;
  EXPECT_EQ(run_to_completion(EXO_ESTIMATOR_EXE, {"--help"}, &err), 0) << err;
}

TEST(EstimatorService, BadJointCountExitsTwoWithAMessage) {
  std::string err;
  EXPECT_EQ(run_to_completion(EXO_ESTIMATOR_EXE, {"--joints", "3", "--qos-file", qos_file()}, &err),
            2);
  EXPECT_NE(err.find("--joints: 3 not in {1,4}"), std::string::npos) << err;
}

TEST(EstimatorService, PublishesOneJointStatePerSensorFrameWithItsIndexAndStamp) {
  const std::string suite = "estimator";
  ServiceProcess service(EXO_ESTIMATOR_EXE, {"--joints", "4"}, suite,
                         std::string(EXO_BINARY_DIR) + "/estimator_service_test");
  dds::DdsContext context(context_config(suite, "estimator-test"));
  SensorFrameWriter writer(context, "sensor_frame", "stream_1khz");
  std::mutex mutex;
  std::map<std::uint64_t, exo::msg::JointState> received;  // by sample_index
  JointStateReader reader(context, "joint_state", "stream_1khz",
                          [&](const exo::msg::JointState& s, const dds::SampleMeta&) {
                            std::lock_guard<std::mutex> lock(mutex);
                            received[s.sample_index()] = s;
                          });
  ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, 10s)) << service.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(reader, 1, 10s)) << service.stderr_text();

  // 400 frames at ~1 kHz: joint j at (j + 1) x 0.1 rad, standing still; stamps are fake sensing
  // times the estimator must pass through unchanged.
  exo::msg::SensorFrame frame;
  frame.joint_count(4);
  frame.node_ok_mask(0xF);
  frame.imu_acceleration()[2] = 9.81f;
  for (std::size_t j = 0; j < 4; ++j) {
    frame.encoder_ticks()[j] =
        static_cast<std::int32_t>(std::lround(0.1 * static_cast<double>(j + 1) * kTicksPerRad));
  }
  // Discovery is per direction: the service's writer may not know our reader yet although our
  // reader knows it. Prime with index 999 (repeats are answered, not filtered) until an answer
  // comes back, then send the measured stream.
  frame.sample_index(999);
  ASSERT_TRUE(exo::test::wait_until(
      [&] {
        writer.publish(frame, 4'999'000'000ULL);
        std::lock_guard<std::mutex> lock(mutex);
        return received.count(999) == 1;
      },
      10s))
      << service.stderr_text();
  const std::uint64_t kFrames = 400;
  for (std::uint64_t k = 0; k < kFrames; ++k) {
    frame.sample_index(1000 + k);
    writer.publish(frame, 5'000'000'000ULL + k * 1'000'000ULL);
    std::this_thread::sleep_for(1ms);
  }
  // Best effort may drop the very last frame; re-sends of the same index are answered too.
  for (int i = 0; i < 20; ++i) {
    writer.publish(frame, 5'000'000'000ULL + (kFrames - 1) * 1'000'000ULL);
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(exo::test::wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return received.count(1000 + kFrames - 1) == 1;
      },
      5s))
      << service.stderr_text();

  {
    std::lock_guard<std::mutex> lock(mutex);
    // Best effort over SHM/loopback: nearly all frames make it; each answer is for its frame.
    std::string missing;
    for (std::uint64_t k = 1000; k < 1000 + kFrames; ++k) {
      if (!received.count(k)) missing += " " + std::to_string(k);
    }
    EXPECT_GE(received.size(), kFrames * 9 / 10) << "missing:" << missing;
    received.erase(999);
    for (const auto& [index, state] : received) {
      ASSERT_GE(index, 1000U);
      EXPECT_EQ(state.header().stamp_ns(), 5'000'000'000ULL + (index - 1000) * 1'000'000ULL);
      EXPECT_EQ(state.joint_count(), 4U);
    }
    const auto& last = received.at(1000 + kFrames - 1);
    for (std::size_t j = 0; j < 4; ++j) {
      EXPECT_NEAR(last.position()[j], 0.1 * static_cast<double>(j + 1), 1e-4) << "joint " << j;
      EXPECT_NEAR(last.velocity()[j], 0.0, 1e-3) << "joint " << j;
    }
  }
  EXPECT_EQ(service.terminate_and_wait(10s), 0) << service.stderr_text();
  EXPECT_NE(service.stderr_text().find("stopped frames="), std::string::npos)
      << service.stderr_text();
}

}  // namespace
}  // namespace exo::service_test
