// A buggy or compromised gateway (the test, on DDS domain 213) sends sensor_frame messages to a
// real exo-estimator and a real exo-gait: a walking pattern (joint angles on a sine, insoles
// loaded in stance, IMU at rest) with every 10th frame hostile after the first second:
// Inf / negative / beyond-12-bit plantar pressures, NaN / Inf / beyond-range IMU values,
// encoder ticks outside the feedback frame's 19-bit range, joint_count 0, 1 and 5, node_status 7 and 255,
// stamps 10 s and 2^64 ahead, a sample_index 3 behind. Asserted on every joint_state and
// gait_phase they publish:
//   - nothing non-finite, no position off the true angle by more than 5 mrad, no velocity beyond
//     what the motion has, gait phases valid with progress in [0, 1) (no value derived from the
//     hostile input);
//   - a frame rejected whole (the estimator: joint_count, node_status, future stamp; exo-gait:
//     plantar values too) is answered by nothing (no output carries its index); a frame behind
//     the last one is answered with the previous estimate again (its values exactly);
//   - a NaN plantar pressure means "not measured" (what the gateway sends in a cycle that brought
//     no plantar frame from that leg): exo-gait classifies the frame, leaves that cell as it was
//     and counts it in its summary (plantar_unmeasured_frames), as many as were sent;
//   - the rejections are counted, by reason, in both summaries (exactly what was sent minus the
//     frames the reader lost) and logged as they happen;
//   - the same counters reach the operator on the status topics (EstimatorStatus, GaitStatus): the
//     last status after the run equals the summary, counter by counter, and its last rejection
//     names a reason and the index of a frame that was sent with that fault.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "estimation/absolute_encoder.hpp"
#include "fault_process.hpp"

namespace exo::fault_test {
namespace {

using namespace std::chrono_literals;
namespace topics = dds::topics;
using Clock = std::chrono::steady_clock;

constexpr std::uint32_t kDomain = 213;
constexpr double kPi = 3.141592653589793;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfF = std::numeric_limits<float>::infinity();

std::uint64_t monotonic_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::uint64_t>(now.tv_sec) * 1'000'000'000ULL +
         static_cast<std::uint64_t>(now.tv_nsec);
}

// The true joint angle of joint j at sample s: 0.3 + 0.2 sin(pi t + j) rad (0.63 rad/s peak).
double angle(std::size_t j, std::uint64_t s) {
  return 0.3 + 0.2 * std::sin(kPi * 0.001 * static_cast<double>(s) + static_cast<double>(j));
}
constexpr double kMaxVelocity = 0.2 * kPi;  // 0.63 rad/s

// Insoles (the gait unit test's pattern): a 1.1 s stride, stance 62 %, the right leg half a
// stride behind; heel loaded in the first 70 % of stance, toe in the last 80 %.
constexpr double kStride_s = 1.1;
bool in_stance(double t, double offset_s) {
  return std::fmod(t - offset_s + 10.0 * kStride_s, kStride_s) / kStride_s < 0.62;
}
void insoles(std::uint64_t s, msg::SensorFrame& f) {
  const double t = 0.001 * static_cast<double>(s);
  const double offsets[2] = {0.0, 0.5 * kStride_s};
  for (std::size_t leg = 0; leg < 2; ++leg) {
    const double ripple = 3.0 * std::sin(37.0 * t + static_cast<double>(leg));
    double heel = 40.0 + ripple, toe = 40.0 + ripple;
    if (in_stance(t, offsets[leg])) {
      const double within =
          std::fmod(t - offsets[leg] + 10.0 * kStride_s, kStride_s) / kStride_s / 0.62;
      if (within < 0.7) heel += 900.0;
      if (within > 0.2) toe += 700.0;
    }
    f.plantar_pressure()[2 * leg] = static_cast<float>(heel);
    f.plantar_pressure()[2 * leg + 1] = static_cast<float>(toe);
  }
}

void good_frame(std::uint64_t s, msg::SensorFrame& f) {
  f = msg::SensorFrame{};
  f.joint_count(4);
  for (std::size_t j = 0; j < 4; ++j)
    f.encoder_ticks()[j] = estimation::angle_to_ticks(angle(j, s), estimation::kFeedbackTickBits);
  insoles(s, f);
  f.imu_acceleration({0.0f, 0.0f, 9.81f});
  f.imu_angular_rate({0.0f, 0.0f, 0.0f});
  f.node_ok_mask(0xF);
  f.node_status({0, 0, 0, 0});  // kActive
  f.sample_index(s);
}

enum class Kind {
  kGood,
  kNanPlantar,
  kInfPlantar,
  kPlantarBeyond,  // 5000 counts (12-bit ADC: <= 4095)
  kPlantarNegative,
  kNanImuAcceleration,
  kInfImuRate,
  kImuBeyond,  // 1e6 m/s^2
  kTicksNegative,
  kTicksBeyond,  // 524288 (2^19: the feedback frame's ticks end at 2^19 - 1)
  kTicksMax,     // 2^31 - 1
  kJointCountZero,
  kJointCountOne,
  kJointCountFive,
  kNodeStatus7,
  kNodeStatus255,
  kFutureStamp,     // 10 s ahead
  kFarFutureStamp,  // 2^64 - 2
  kBackwards,       // sample_index 3 behind (the frame of this index is not sent)
};
constexpr int kKinds = 19;
const char* kKindNames[kKinds] = {
    "good",          "NaN plantar",   "+Inf plantar",  "plantar 5000",
    "plantar -1",    "NaN IMU acc",   "+Inf IMU rate", "IMU 1e6",
    "ticks -1",      "ticks 524288",  "ticks 2^31-1",  "joint_count 0",
    "joint_count 1", "joint_count 5", "node_status 7", "node_status 255",
    "stamp +10 s",   "stamp 2^64-2",  "index 3 behind"};

bool plantar_bad(Kind k) { return k >= Kind::kInfPlantar && k <= Kind::kPlantarNegative; }
bool imu_bad(Kind k) { return k >= Kind::kNanImuAcceleration && k <= Kind::kImuBeyond; }
bool ticks_bad(Kind k) { return k >= Kind::kTicksNegative && k <= Kind::kTicksMax; }
bool shape_bad(Kind k) { return k >= Kind::kJointCountZero && k <= Kind::kJointCountFive; }
bool status_bad(Kind k) { return k == Kind::kNodeStatus7 || k == Kind::kNodeStatus255; }
bool stamp_bad(Kind k) { return k == Kind::kFutureStamp || k == Kind::kFarFutureStamp; }
bool estimator_rejects(Kind k) { return shape_bad(k) || status_bad(k) || stamp_bad(k); }
bool gait_rejects(Kind k) { return estimator_rejects(k) || plantar_bad(k); }

constexpr std::uint64_t kFirst = 1, kHostileFrom = 1000, kLast = 8000;
Kind kind_of(std::uint64_t s) {
  if (s < kHostileFrom || s % 10 != 0) return Kind::kGood;
  return static_cast<Kind>(1 + (s / 10) % (kKinds - 1));
}

struct StateRecord {
  std::uint64_t index;
  std::array<double, 4> position, velocity, acceleration;
  double speed;
};
struct PhaseRecord {
  std::uint64_t index;
  msg::LegPhase left, right;
  double left_progress, right_progress, left_frequency, right_frequency, left_load, right_load;
};
PhaseRecord record_of(const msg::GaitPhase& g) {
  return {g.sample_index(),        g.left(),
          g.right(),               g.left_progress(),
          g.right_progress(),      g.left_cycle_frequency_hz(),
          g.right_cycle_frequency_hz(), g.left_load_fraction(),
          g.right_load_fraction()};
}

// key=value tokens of the last line containing `marker`.
std::map<std::string, std::uint64_t> summary(const std::string& log, const std::string& marker) {
  std::istringstream lines(log);
  std::string line, last;
  while (std::getline(lines, line)) {
    if (line.find(marker) != std::string::npos) last = line;
  }
  std::map<std::string, std::uint64_t> fields;
  static const std::regex kToken(R"(([a-z_]+)=([0-9]+)\b)");
  for (std::sregex_iterator it(last.begin(), last.end(), kToken), end; it != end; ++it) {
    fields[(*it)[1]] = std::stoull((*it)[2]);
  }
  return fields;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(HostileSensorFrame, NothingNonFiniteOrDerivedFromBadFramesReachesJointStateOrGaitPhase) {
  const std::string dir = output_directory("hostile_sensor_frame");
  ServiceProcess estimator(EXO_ESTIMATOR_EXE, {"--joints", "4", "--status-period-ms", "200"},
                           kDomain, "hostile_sf", dir + "/estimator");
  ServiceProcess gait(EXO_GAIT_EXE, {"--joints", "4", "--status-period-ms", "200"}, kDomain,
                      "hostile_sf", dir + "/gait");
  dds::DdsContext context(context_config(kDomain, "hostile_sf", "gateway-peer"));
  dds::Writer frames(context, topics::kSensorFrame);
  std::mutex mutex;
  std::vector<StateRecord> states;
  std::vector<PhaseRecord> phases;
  states.reserve(10000);
  phases.reserve(10000);
  dds::Reader state_reader(context, topics::kJointState.with_profile(dds::qos::kStream1kHzLog),
                           [&](const msg::JointState& st, const dds::SampleMeta&) {
                             StateRecord r{st.sample_index(), {}, {}, {}, st.walking_speed()};
                             for (std::size_t j = 0; j < 4; ++j) {
                               r.position[j] = st.position()[j];
                               r.velocity[j] = st.velocity()[j];
                               r.acceleration[j] = st.acceleration()[j];
                             }
                             if (st.joint_count() != 4) r.speed = kNan;  // flagged below
                             std::lock_guard<std::mutex> lock(mutex);
                             states.push_back(r);
                           });
  dds::Reader phase_reader(
      context, topics::kGaitPhase.with_profile(dds::qos::kStream1kHzLog),
      [&](const msg::GaitPhase& g, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex);
        phases.push_back(record_of(g));
      });
  LatestReader estimator_status(context, topics::kEstimatorStatus);
  LatestReader gait_status(context, topics::kGaitStatus);
  ASSERT_TRUE(exo::test::wait_for_matched(frames, 2, 15s))
      << estimator.stderr_text() << gait.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(state_reader, 1, 15s)) << estimator.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(phase_reader, 1, 15s)) << gait.stderr_text();
  std::this_thread::sleep_for(300ms);  // both directions matched on both sides

  std::array<std::uint64_t, kKinds> sent{};
  msg::SensorFrame f;
  auto next = Clock::now();
  for (std::uint64_t s = kFirst; s <= kLast; ++s) {
    const Kind kind = kind_of(s);
    good_frame(s, f);
    std::uint64_t stamp = 0;
    const std::size_t j = (s / 200) % 4;
    switch (kind) {
      case Kind::kGood:
        break;
      case Kind::kNanPlantar:
        f.plantar_pressure()[j] = kNanF;
        break;
      case Kind::kInfPlantar:
        f.plantar_pressure()[j] = kInfF;
        break;
      case Kind::kPlantarBeyond:
        f.plantar_pressure()[j] = 5000.0f;
        break;
      case Kind::kPlantarNegative:
        f.plantar_pressure()[j] = -1.0f;
        break;
      case Kind::kNanImuAcceleration:
        f.imu_acceleration()[j % 3] = kNanF;
        break;
      case Kind::kInfImuRate:
        f.imu_angular_rate()[j % 3] = kInfF;
        break;
      case Kind::kImuBeyond:
        f.imu_acceleration()[j % 3] = 1e6f;
        break;
      case Kind::kTicksNegative:
        f.encoder_ticks()[j] = -1;
        break;
      case Kind::kTicksBeyond:
        f.encoder_ticks()[j] = 524288;
        break;
      case Kind::kTicksMax:
        f.encoder_ticks()[j] = std::numeric_limits<std::int32_t>::max();
        break;
      case Kind::kJointCountZero:
        f.joint_count(0);
        break;
      case Kind::kJointCountOne:
        f.joint_count(1);
        break;
      case Kind::kJointCountFive:
        f.joint_count(5);
        break;
      case Kind::kNodeStatus7:
        f.node_status()[j] = 7;
        break;
      case Kind::kNodeStatus255:
        f.node_status()[j] = 255;
        break;
      case Kind::kFutureStamp:
        stamp = monotonic_ns() + 10'000'000'000ULL;
        break;
      case Kind::kFarFutureStamp:
        stamp = std::numeric_limits<std::uint64_t>::max() - 1;
        break;
      case Kind::kBackwards:
        f.sample_index(s - 3);
        break;
    }
    ++sent[static_cast<std::size_t>(kind)];
    if (stamp != 0) {
      frames.publish(f, stamp);
    } else {
      frames.publish(f);
    }
    next += 1ms;
    std::this_thread::sleep_until(next);
  }
  std::printf("sensor frames sent:");
  for (int k = 0; k < kKinds; ++k)
    std::printf(" %s %llu;", kKindNames[k],
                static_cast<unsigned long long>(sent[static_cast<std::size_t>(k)]));
  std::printf("\n");
  std::this_thread::sleep_for(300ms);  // the last outputs; the logs' 50 ms rejection lines
  // A status published from now on counts every frame the services got (none is in flight: the
  // last was sent 300 ms ago; they publish every 200 ms).
  const std::uint64_t settled_ns = monotonic_ns();
  const auto e_status = estimator_status.wait_for(
      [&](const msg::EstimatorStatus& st) { return st.header().stamp_ns() > settled_ns; }, 5s);
  const auto g_status = gait_status.wait_for(
      [&](const msg::GaitStatus& st) { return st.header().stamp_ns() > settled_ns; }, 5s);
  EXPECT_EQ(estimator.signal_and_wait(SIGTERM, 10s), 0) << estimator.stderr_text();
  EXPECT_EQ(gait.signal_and_wait(SIGTERM, 10s), 0) << gait.stderr_text();
  std::vector<StateRecord> st;
  std::vector<PhaseRecord> ph;
  {
    std::lock_guard<std::mutex> lock(mutex);
    st = states;
    ph = phases;
  }

  // joint_state: finite, on the true angle, plausible velocity; nothing for a rejected frame; a
  // frame behind answered with the previous estimate.
  std::size_t non_finite = 0, off_angle = 0, too_fast = 0, for_rejected = 0, behind = 0,
              behind_changed = 0;
  // Tight bounds where the estimator saw a steady stream: the record and the 20 before it (in
  // arrival order) at most 2 samples apart (a rejected frame leaves a gap of 1). After a longer
  // gap (frames lost on the best-effort stream of this loaded VM) the filter's prediction and
  // correction overshoot: loose bounds there, still far from what one accepted hostile reading
  // would do (a tick value off by >= 0.1 rad, or >= 100 rad/s in one 1 ms step).
  double worst_angle_error = 0.0, worst_velocity = 0.0, worst_angle_error_gap = 0.0,
         worst_velocity_gap = 0.0;
  std::size_t steady = 0, after_gap = 0;
  constexpr double kAngleBound = 5e-3, kAngleBoundGap = 0.05;
  constexpr double kVelocityBound = 1.5 * kMaxVelocity, kVelocityBoundGap = 50.0;
  std::size_t run = 0;  // records in a row at most 2 samples apart
  for (std::size_t i = 0; i < st.size(); ++i) {
    const StateRecord& r = st[i];
    bool finite = std::isfinite(r.speed);
    for (std::size_t j = 0; j < 4; ++j) {
      finite = finite && std::isfinite(r.position[j]) && std::isfinite(r.velocity[j]) &&
               std::isfinite(r.acceleration[j]);
    }
    non_finite += !finite;
    if (!finite) continue;
    // The index this record answers: a "behind" frame carries s - 3.
    const bool is_behind = r.index + 3 <= kLast && kind_of(r.index + 3) == Kind::kBackwards &&
                           i > 0 && st[i - 1].index > r.index;
    if (is_behind) {
      ++behind;
      behind_changed += r.position != st[i - 1].position || r.velocity != st[i - 1].velocity;
      continue;
    }
    run = i > 0 && r.index > st[i - 1].index && r.index - st[i - 1].index <= 2 ? run + 1 : 0;
    const Kind kind = kind_of(r.index);
    for_rejected += estimator_rejects(kind) || kind == Kind::kBackwards;
    if (r.index < 200) continue;  // the filters settle
    const bool is_steady = run >= 20;
    ++(is_steady ? steady : after_gap);
    for (std::size_t j = 0; j < 4; ++j) {
      const double error = std::abs(r.position[j] - angle(j, r.index));
      const double speed = std::abs(r.velocity[j]);
      double& worst_error = is_steady ? worst_angle_error : worst_angle_error_gap;
      double& worst_speed = is_steady ? worst_velocity : worst_velocity_gap;
      worst_error = std::max(worst_error, error);
      worst_speed = std::max(worst_speed, speed);
      const bool off = error > (is_steady ? kAngleBound : kAngleBoundGap);
      const bool fast = speed > (is_steady ? kVelocityBound : kVelocityBoundGap);
      off_angle += off;
      too_fast += fast;
      if (off || fast) {
        ADD_FAILURE() << "joint_state " << r.index << " (" << kKindNames[static_cast<int>(kind)]
                      << (is_steady ? ", steady" : ", after a gap") << ") joint " << j
                      << ": angle error " << error << " rad, velocity " << r.velocity[j]
                      << " rad/s";
      }
    }
  }
  std::printf(
      "joint_state: %zu received, %zu non-finite; %zu steady: worst angle error %.2f mrad, "
      "largest |velocity| %.2f rad/s (true peak %.2f); %zu after a gap: %.2f mrad, %.2f "
      "rad/s; %zu out of bounds; %zu for rejected frames, %zu behind (%zu changed)\n",
      st.size(), non_finite, steady, worst_angle_error * 1e3, worst_velocity, kMaxVelocity,
      after_gap, worst_angle_error_gap * 1e3, worst_velocity_gap, off_angle + too_fast,
      for_rejected, behind, behind_changed);
  EXPECT_GT(steady, kLast / 4);
  EXPECT_GT(st.size(), kLast / 2);
  EXPECT_EQ(non_finite, 0U);
  EXPECT_EQ(off_angle, 0U);
  EXPECT_EQ(too_fast, 0U);
  EXPECT_EQ(for_rejected, 0U) << "a joint_state answered a rejected frame";
  EXPECT_GT(behind, 0U);
  EXPECT_EQ(behind_changed, 0U) << "a frame behind the last one moved the estimate";

  // gait_phase: valid, finite, in range; nothing for a rejected frame; phases follow the pattern.
  std::size_t invalid = 0, phase_for_rejected = 0, checked = 0, agree = 0, phase_behind = 0,
              phase_behind_changed = 0;
  for (std::size_t i = 0; i < ph.size(); ++i) {
    const PhaseRecord& r = ph[i];
    const auto valid_phase = [](msg::LegPhase p) {
      return p == msg::PHASE_UNKNOWN || p == msg::PHASE_STANCE || p == msg::PHASE_SWING;
    };
    const bool ok = valid_phase(r.left) && valid_phase(r.right) && r.left_progress >= 0.0 &&
                    r.left_progress < 1.0 && r.right_progress >= 0.0 && r.right_progress < 1.0 &&
                    r.left_frequency >= 0.0 && r.left_frequency < 5.0 && r.right_frequency >= 0.0 &&
                    r.right_frequency < 5.0 && std::isfinite(r.left_load) &&
                    std::isfinite(r.right_load);
    invalid += !ok;
    const bool is_behind = r.index + 3 <= kLast && kind_of(r.index + 3) == Kind::kBackwards &&
                           i > 0 && ph[i - 1].index > r.index;
    if (is_behind) {
      ++phase_behind;
      phase_behind_changed += r.left != ph[i - 1].left ||
                              r.left_progress != ph[i - 1].left_progress ||
                              r.left_load != ph[i - 1].left_load;
      continue;
    }
    const Kind kind = kind_of(r.index);
    phase_for_rejected += gait_rejects(kind) || kind == Kind::kBackwards;
    const double t = 0.001 * static_cast<double>(r.index);
    if (t < 6.0) continue;  // the classifier adapts its levels and stride period
    ++checked;
    agree += (r.left == msg::PHASE_STANCE) == in_stance(t, 0.0) &&
             (r.right == msg::PHASE_STANCE) == in_stance(t, 0.5 * kStride_s);
  }
  std::printf(
      "gait_phase: %zu received, %zu invalid, %zu for rejected frames, both legs agree "
      "with the pattern %zu of %zu after 6 s, %zu behind (%zu changed)\n",
      ph.size(), invalid, phase_for_rejected, agree, checked, phase_behind, phase_behind_changed);
  EXPECT_GT(ph.size(), kLast / 2);
  EXPECT_EQ(invalid, 0U);
  EXPECT_EQ(phase_for_rejected, 0U) << "a gait_phase answered a rejected frame";
  EXPECT_GT(phase_behind, 0U);
  EXPECT_EQ(phase_behind_changed, 0U);
  ASSERT_GT(checked, 1000U);
  // The debounce delays each transition by up to ~30 ms per leg (the unit test: >= 95 % per leg).
  EXPECT_GE(static_cast<double>(agree) / static_cast<double>(checked), 0.9);

  // Counted by reason (the summaries) and logged as they happened.
  std::uint64_t plantar = 0, imu = 0, ticks = 0, shape = 0, status = 0, stamps = 0;
  for (int k = 0; k < kKinds; ++k) {
    const Kind kind = static_cast<Kind>(k);
    const std::uint64_t n = sent[static_cast<std::size_t>(k)];
    plantar += plantar_bad(kind) ? n : 0;
    imu += imu_bad(kind) ? n : 0;
    ticks += ticks_bad(kind) ? n : 0;
    shape += shape_bad(kind) ? n : 0;
    status += status_bad(kind) ? n : 0;
    stamps += stamp_bad(kind) ? n : 0;
  }
  const std::string elog = estimator.stderr_text(), glog = gait.stderr_text();
  const auto e = summary(elog, "stopped frames="), g = summary(glog, "stopped frames=");
  ASSERT_TRUE(e.count("sensor_frames_lost")) << elog;
  ASSERT_TRUE(g.count("sensor_frames_lost")) << glog;
  const std::uint64_t e_lost = e.at("sensor_frames_lost"), g_lost = g.at("sensor_frames_lost");
  std::printf(
      "estimator summary: frames %llu, rejected joint_count %llu node_status %llu "
      "future_stamp %llu (sent %llu %llu %llu), imu_rejected %llu (sent %llu), lost %llu\n",
      static_cast<unsigned long long>(e.at("frames")),
      static_cast<unsigned long long>(e.at("joint_count_mismatches")),
      static_cast<unsigned long long>(e.at("node_status_invalid")),
      static_cast<unsigned long long>(e.at("future_stamps")),
      static_cast<unsigned long long>(shape), static_cast<unsigned long long>(status),
      static_cast<unsigned long long>(stamps),
      static_cast<unsigned long long>(e.at("imu_rejected")), static_cast<unsigned long long>(imu),
      static_cast<unsigned long long>(e_lost));
  std::printf("gait summary: frames %llu, rejected %llu (sent %llu), lost %llu\n",
              static_cast<unsigned long long>(g.at("frames")),
              static_cast<unsigned long long>(g.at("rejected_frames")),
              static_cast<unsigned long long>(plantar + shape + status + stamps),
              static_cast<unsigned long long>(g_lost));
  // What the test received is what they published, less what its own reader lost.
  EXPECT_LE(st.size(), e.at("published"));
  EXPECT_GE(st.size(), (e.at("published") * 8) / 10);
  EXPECT_LE(ph.size(), g.at("published"));
  EXPECT_GE(ph.size(), (g.at("published") * 8) / 10);
  auto expect_count = [](std::uint64_t counted, std::uint64_t sent_n, std::uint64_t lost,
                         const char* what) {
    EXPECT_LE(counted, sent_n) << what;
    EXPECT_GE(counted + lost, sent_n) << what;
  };
  expect_count(e.at("joint_count_mismatches"), shape, e_lost, "estimator joint_count");
  expect_count(e.at("node_status_invalid"), status, e_lost, "estimator node_status");
  expect_count(e.at("future_stamps"), stamps, e_lost, "estimator future stamps");
  expect_count(e.at("imu_rejected"), imu, e_lost, "estimator IMU");
  expect_count(g.at("rejected_frames"), plantar + shape + status + stamps, g_lost, "gait");
  EXPECT_TRUE(has(elog, "sensor_frame input rejected: frames joint_count=")) << elog;
  EXPECT_TRUE(has(elog, "encoder_readings=" + std::to_string(ticks)) || e_lost > 0) << elog;
  EXPECT_TRUE(has(glog, "sensor_frame rejected: plantar_pressure=")) << glog;

  // The status topics: what an operator (exo-monitor's summary.json) reads while it runs.
  ASSERT_TRUE(e_status.has_value()) << "no estimator_status after the run\n" << elog;
  ASSERT_TRUE(g_status.has_value()) << "no gait_status after the run\n" << glog;
  const msg::EstimatorStatus& es = *e_status;
  const msg::GaitStatus& gs = *g_status;
  std::printf(
      "estimator_status: received %llu accepted %llu rejected %llu (joint_count %llu node_status "
      "%llu future_stamp %llu) imu %llu encoder_readings %llu lost %llu, last %d at %llu\n",
      static_cast<unsigned long long>(es.frames_received()),
      static_cast<unsigned long long>(es.frames_accepted()),
      static_cast<unsigned long long>(es.frames_rejected()),
      static_cast<unsigned long long>(es.joint_count_mismatches()),
      static_cast<unsigned long long>(es.node_status_invalid()),
      static_cast<unsigned long long>(es.future_stamps()),
      static_cast<unsigned long long>(es.imu_rejected()),
      static_cast<unsigned long long>(es.encoder_readings_rejected()),
      static_cast<unsigned long long>(es.sensor_frames_lost()),
      static_cast<int>(es.last_rejection()),
      static_cast<unsigned long long>(es.last_rejection_sample_index()));
  std::printf(
      "gait_status: received %llu accepted %llu rejected %llu (plantar %llu joint_count %llu "
      "node_status %llu future_stamp %llu) lost %llu, last %d at %llu\n",
      static_cast<unsigned long long>(gs.frames_received()),
      static_cast<unsigned long long>(gs.frames_accepted()),
      static_cast<unsigned long long>(gs.frames_rejected()),
      static_cast<unsigned long long>(gs.plantar_pressure_invalid()),
      static_cast<unsigned long long>(gs.joint_count_mismatches()),
      static_cast<unsigned long long>(gs.node_status_invalid()),
      static_cast<unsigned long long>(gs.future_stamps()),
      static_cast<unsigned long long>(gs.sensor_frames_lost()),
      static_cast<int>(gs.last_rejection()),
      static_cast<unsigned long long>(gs.last_rejection_sample_index()));
  // The status and the summary count the same frames.
  EXPECT_EQ(es.frames_received(), e.at("frames"));
  EXPECT_EQ(es.frames_rejected(), e.at("rejected_frames"));
  EXPECT_EQ(es.frames_accepted() + es.frames_rejected(), es.frames_received());
  EXPECT_EQ(es.joint_count_mismatches(), e.at("joint_count_mismatches"));
  EXPECT_EQ(es.node_status_invalid(), e.at("node_status_invalid"));
  EXPECT_EQ(es.future_stamps(), e.at("future_stamps"));
  EXPECT_EQ(es.imu_rejected(), e.at("imu_rejected"));
  EXPECT_EQ(es.sensor_frames_lost(), e_lost);
  EXPECT_EQ(es.repeated_frames(), e.at("repeated"));
  EXPECT_EQ(gs.frames_received(), g.at("frames"));
  EXPECT_EQ(gs.frames_rejected(), g.at("rejected_frames"));
  EXPECT_EQ(gs.frames_accepted() + gs.frames_rejected(), gs.frames_received());
  EXPECT_EQ(gs.sensor_frames_lost(), g_lost);
  EXPECT_EQ(gs.repeated_frames(), g.at("repeated"));
  EXPECT_EQ(gs.plantar_pressure_invalid() + gs.joint_count_mismatches() +
                gs.node_status_invalid() + gs.future_stamps(),
            gs.frames_rejected());
  // By reason, against what was sent (less what the reader lost): gait's reasons one by one too.
  expect_count(es.encoder_readings_rejected(), ticks, e_lost, "estimator_status encoder readings");
  expect_count(gs.plantar_pressure_invalid(), plantar, g_lost, "gait_status plantar");
  ASSERT_TRUE(g.count("plantar_unmeasured_frames")) << glog;
  expect_count(g.at("plantar_unmeasured_frames"), sent[static_cast<std::size_t>(Kind::kNanPlantar)],
               g_lost, "gait summary plantar_unmeasured_frames (NaN: classified, not rejected)");
  expect_count(gs.joint_count_mismatches(), shape, g_lost, "gait_status joint_count");
  expect_count(gs.node_status_invalid(), status, g_lost, "gait_status node_status");
  expect_count(gs.future_stamps(), stamps, g_lost, "gait_status future stamps");
  // The last rejection: a reason, and the index of a frame sent with that very fault, among the
  // last hostile frames (15 of the last 20 are rejected by the estimator, 10 by exo-gait: the
  // reader would have to lose all of them).
  const auto estimator_reason = [](Kind k) {
    return shape_bad(k)    ? msg::SENSOR_FRAME_REJECTION_JOINT_COUNT
           : status_bad(k) ? msg::SENSOR_FRAME_REJECTION_NODE_STATUS
           : stamp_bad(k)  ? msg::SENSOR_FRAME_REJECTION_FUTURE_STAMP
           : imu_bad(k)    ? msg::SENSOR_FRAME_REJECTION_IMU
           : ticks_bad(k)  ? msg::SENSOR_FRAME_REJECTION_ENCODER_READING
                           : msg::SENSOR_FRAME_REJECTION_NONE;
  };
  const auto gait_reason = [](Kind k) {
    return plantar_bad(k)  ? msg::SENSOR_FRAME_REJECTION_PLANTAR_PRESSURE
           : shape_bad(k)  ? msg::SENSOR_FRAME_REJECTION_JOINT_COUNT
           : status_bad(k) ? msg::SENSOR_FRAME_REJECTION_NODE_STATUS
           : stamp_bad(k)  ? msg::SENSOR_FRAME_REJECTION_FUTURE_STAMP
                           : msg::SENSOR_FRAME_REJECTION_NONE;
  };
  EXPECT_NE(es.last_rejection(), msg::SENSOR_FRAME_REJECTION_NONE);
  EXPECT_EQ(es.last_rejection(), estimator_reason(kind_of(es.last_rejection_sample_index())));
  EXPECT_GE(es.last_rejection_sample_index(), kLast - 200);
  EXPECT_NE(gs.last_rejection(), msg::SENSOR_FRAME_REJECTION_NONE);
  EXPECT_EQ(gs.last_rejection(), gait_reason(kind_of(gs.last_rejection_sample_index())));
  EXPECT_GE(gs.last_rejection_sample_index(), kLast - 200);
}

// The left foot's plantar source stops (NaN in every frame: what the gateway sends when no
// plantar frame comes) for 1 s while everything else goes on: the real exo-gait classifies the
// left leg `unknown` with no load once it has been silent for its plantar_timeout_ms (100 ms),
// logs it once, counts it in its stopped line, leaves the right leg alone, and classifies the left
// leg again when its values come back.
TEST(HostileSensorFrame, AStoppedPlantarSourceReadsUnknownAfterTheTimeoutAndIsLogged) {
  const std::string dir = output_directory("hostile_sensor_frame_stale");
  ServiceProcess gait(EXO_GAIT_EXE, {"--joints", "4", "--status-period-ms", "200"}, kDomain,
                      "hostile_sf_stale", dir + "/gait");
  dds::DdsContext context(context_config(kDomain, "hostile_sf_stale", "gateway-peer"));
  dds::Writer frames(context, topics::kSensorFrame);
  std::mutex mutex;
  std::vector<PhaseRecord> phases;
  phases.reserve(8000);
  dds::Reader phase_reader(
      context, topics::kGaitPhase.with_profile(dds::qos::kStream1kHzLog),
      [&](const msg::GaitPhase& g, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex);
        phases.push_back(record_of(g));
      });
  ASSERT_TRUE(exo::test::wait_for_matched(frames, 1, 15s)) << gait.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(phase_reader, 1, 15s)) << gait.stderr_text();
  std::this_thread::sleep_for(300ms);

  constexpr std::uint64_t kStop = 4000, kResume = 5000, kEnd = 7500;
  msg::SensorFrame f;
  auto next = Clock::now();
  for (std::uint64_t s = kFirst; s <= kEnd; ++s) {
    good_frame(s, f);
    if (s >= kStop && s < kResume) {
      f.plantar_pressure()[0] = kNanF;
      f.plantar_pressure()[1] = kNanF;
    }
    frames.publish(f);
    next += 1ms;
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(gait.signal_and_wait(SIGTERM, 10s), 0) << gait.stderr_text();
  std::vector<PhaseRecord> ph;
  {
    std::lock_guard<std::mutex> lock(mutex);
    ph = phases;
  }
  // Per window: outputs received, the left leg unknown among them, the right leg unknown, and
  // (after the return) the left leg on the pattern.
  std::size_t held = 0, held_unknown = 0, stale = 0, stale_unknown = 0, stale_loaded = 0,
              right_unknown = 0, back = 0, back_agree = 0;
  for (const PhaseRecord& r : ph) {
    const double t = 0.001 * static_cast<double>(r.index);
    if (r.index > 2000) right_unknown += r.right == msg::LegPhase::PHASE_UNKNOWN;
    if (r.index >= kStop && r.index < kStop + 90) {
      ++held;
      held_unknown += r.left == msg::LegPhase::PHASE_UNKNOWN;
    } else if (r.index >= kStop + 110 && r.index < kResume) {
      ++stale;
      stale_unknown += r.left == msg::LegPhase::PHASE_UNKNOWN;
      stale_loaded += r.left_load > 0.0;
    } else if (r.index >= kResume + 1500) {
      ++back;
      const bool stance = in_stance(t, 0.0);
      back_agree += r.left == (stance ? msg::LegPhase::PHASE_STANCE : msg::LegPhase::PHASE_SWING);
    }
  }
  std::printf(
      "left plantar stopped 1 s: first 90 ms %zu of %zu outputs unknown, from 110 ms %zu of %zu "
      "unknown (%zu with a load), right leg unknown %zu, left after the return %zu of %zu on "
      "the pattern\n",
      held_unknown, held, stale_unknown, stale, stale_loaded, right_unknown, back_agree, back);
  ASSERT_GT(stale, 500U) << "too few gait_phase outputs received";
  ASSERT_GT(back, 500U);
  EXPECT_EQ(held_unknown, 0U) << "unknown before the timeout";
  EXPECT_EQ(stale_unknown, stale) << "a known phase for a foot silent beyond the timeout";
  EXPECT_EQ(stale_loaded, 0U);
  EXPECT_EQ(right_unknown, 0U);
  EXPECT_GT(static_cast<double>(back_agree), 0.9 * static_cast<double>(back));
  const std::string glog = gait.stderr_text();
  EXPECT_TRUE(has(glog, "left foot: no plantar value for over 100 ms")) << glog;
  EXPECT_FALSE(has(glog, "right foot: no plantar value")) << glog;
  EXPECT_TRUE(has(glog, "plantar_stale_episodes left=1 right=0")) << glog;
}

}  // namespace
}  // namespace exo::fault_test
