// exo-gait as a child process on a private domain: the test writes SensorFrames with a walking
// plantar pattern and reads the GaitPhases it publishes; SIGTERM must end it cleanly. Also the
// 1-DOF rig (--joints 1: exits 0, nothing to classify) and a bad config.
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
#include "exo_msgs/sensorsPubSubTypes.h"
#include "service_test_support.hpp"

namespace exo::service_test {
namespace {

using namespace std::chrono_literals;
using SensorFrameWriter = dds::Writer<exo::msg::SensorFrame, exo::msg::SensorFramePubSubType>;
using GaitPhaseReader = dds::Reader<exo::msg::GaitPhase, exo::msg::GaitPhasePubSubType>;

TEST(GaitService, OneDofRigHasNothingToClassifyAndExitsZero) {
  std::string err;
  EXPECT_EQ(run_to_completion(EXO_GAIT_EXE, {"--joints", "1", "--qos-file", qos_file()}, &err), 0);
  EXPECT_NE(err.find("nothing to classify"), std::string::npos) << err;
}

TEST(GaitService, BadConfigExitsTwo) {
  std::string err;
  EXPECT_EQ(run_to_completion(EXO_GAIT_EXE, {"--joints", "2"}, &err), 2);
  EXPECT_EQ(run_to_completion(EXO_GAIT_EXE, {"--load-on-fraction", "0.01", "--qos-file", qos_file()},
                              &err),
            2)
      << err;
}

TEST(GaitService, PublishesPhasesOfAWalkingPattern) {
  const std::string suite = "gait";
  ServiceProcess service(EXO_GAIT_EXE, {}, suite, std::string(EXO_BINARY_DIR) + "/gait_service_test");
  dds::DdsContext context(context_config(suite, "gait-test"));
  SensorFrameWriter writer(context, "sensor_frame", "stream_1khz");
  std::mutex mutex;
  std::map<std::uint64_t, exo::msg::GaitPhase> received;
  GaitPhaseReader reader(context, "gait_phase", "stream_1khz",
                         [&](const exo::msg::GaitPhase& s, const dds::SampleMeta&) {
                           std::lock_guard<std::mutex> lock(mutex);
                           received[s.sample_index()] = s;
                         });
  ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, 10s)) << service.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(reader, 1, 10s)) << service.stderr_text();

  // Left foot: stance (heel and toe loaded) for 0.6 s, swing 0.4 s; the right foot half a stride
  // later. The sample index, not the arrival time, is the classifier's clock, so the test sends
  // faster than real time (4 samples per ms) without changing the result.
  exo::msg::SensorFrame frame;
  frame.joint_count(4);
  frame.node_ok_mask(0xF);
  const std::uint64_t kSamples = 6000;
  for (std::uint64_t k = 0; k < kSamples; ++k) {
    const double t = 0.001 * static_cast<double>(k);
    const bool left_stance = std::fmod(t, 1.0) < 0.6;
    const bool right_stance = std::fmod(t + 0.5, 1.0) < 0.6;
    frame.plantar_pressure()[0] = frame.plantar_pressure()[1] = left_stance ? 800.0f : 30.0f;
    frame.plantar_pressure()[2] = frame.plantar_pressure()[3] = right_stance ? 800.0f : 30.0f;
    frame.sample_index(k);
    writer.publish(frame);
    if (k % 4 == 3) std::this_thread::sleep_for(1ms);
  }
  // Best effort may drop the very last frame (or the service's answer to it, while its writer's
  // side of the match with our reader is still being set up): the last frame is re-sent until its
  // answer is in; re-sends of the same index are answered too. A service that died on the way
  // (Fast DDS 2.9.1's data-sharing reader crashed when this burst overtook it: the stream_1khz
  // writer's extra_samples in deploy/qos/exo_qos.xml) is named as such.
  ASSERT_TRUE(exo::test::wait_until(
      [&] {
        writer.publish(frame);
        std::lock_guard<std::mutex> lock(mutex);
        return !received.empty() && received.rbegin()->first == kSamples - 1;
      },
      5s))
      << (service.running() ? "exo-gait runs but did not answer\n" : "exo-gait died\n")
      << service.stderr_text();

  std::lock_guard<std::mutex> lock(mutex);
  std::uint64_t checked = 0, agree = 0;
  for (const auto& [index, phase] : received) {
    const double t = 0.001 * static_cast<double>(index);
    if (t < 3.0) continue;
    ++checked;
    const bool left_stance = std::fmod(t, 1.0) < 0.6;
    const bool right_stance = std::fmod(t + 0.5, 1.0) < 0.6;
    agree += (phase.left() == (left_stance ? exo::msg::PHASE_STANCE : exo::msg::PHASE_SWING) &&
              phase.right() == (right_stance ? exo::msg::PHASE_STANCE : exo::msg::PHASE_SWING))
                 ? 1
                 : 0;
  }
  ASSERT_GT(checked, 1000U);
  EXPECT_GE(static_cast<double>(agree) / static_cast<double>(checked), 0.9);
  const auto& last = received.rbegin()->second;
  EXPECT_GE(last.left_progress(), 0.0);
  EXPECT_LT(last.left_progress(), 1.0);
  EXPECT_GT(last.left_progress() + last.right_progress(), 0.0);  // a stride period was measured

  EXPECT_EQ(service.terminate_and_wait(10s), 0) << service.stderr_text();
}

}  // namespace
}  // namespace exo::service_test
