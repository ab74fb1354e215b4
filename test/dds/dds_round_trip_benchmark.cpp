// DDS round trip between two processes (reported by `deploy/exo bench`, never asserted): the
// controller's hop on the cluster's own types, topics and QoS. `ping` publishes a JointState
// (best-effort, keep-last 1) at a fixed period and waits for the JointCommand that `pong` answers
// with the same sample_index; the round trip is from just before the write to the reader
// callback that delivers the answer. Private domain and topic prefix.
//
// How the samples travel. Between processes on one host Fast DDS delivers plain (fixed-size)
// types such as these by data-sharing (the reader reads the writer's shared-memory history)
// whatever the participant's transports: that is the cluster's 1 kHz path today
// (--delivery datasharing, the stream_1khz profile). With --delivery transport the endpoints use
// round_trip_qos.xml (stream_1khz with data-sharing off) and the participant's transport carries
// them, chosen with the services' options: --participant-profile round_trip_shm (shared memory
// only, from round_trip_qos.xml; the cluster's exo_localhost has SHM and UDP, and Fast DDS then
// sends each sample over UDP too) or --transport udp --interfaces 127.0.0.1 --peers 127.0.0.1.
//
// What ping reports so that the run shows which one it was: the UDP datagrams its network
// namespace sent while it measured (/proc/self/net/snmp, Udp OutDatagrams; run both processes in
// a namespace of their own, `unshare --net` as deploy/exo bench does, and the count is theirs
// alone: ~2 per round trip over UDP, ~0 otherwise), and the Fast DDS shared-memory files it has
// mapped (/proc/self/maps): data-sharing segments (fast_datasharing_*) and SHM transport segments
// (fastrtps_*).
//
//   bench_dds_round_trip --role pong --domain 230 --topic-prefix bench &
//   bench_dds_round_trip --role ping --domain 230 --topic-prefix bench --duration-s 5 --json
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <nlohmann/json.hpp>

#include "dds/context.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/writer.hpp"
#include "service/service_options.hpp"

namespace {

using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

constexpr const char* kTransportProfile = "round_trip_transport";

struct Settings {
  std::string role = "ping";
  std::string delivery = "datasharing";  // datasharing | transport
  std::string round_trip_qos_file = EXO_ROUND_TRIP_QOS_FILE;
  double duration_s = 5.0;
  int period_us = 1000;
  int warmup_round_trips = 200;
  int timeout_ms = 100;  // an answer later than this is lost
  double match_timeout_s = 10.0;
  bool json = false;
};

// Udp OutDatagrams of this network namespace; nullopt where /proc does not say.
std::optional<std::uint64_t> udp_out_datagrams() {
  std::ifstream snmp("/proc/self/net/snmp");
  std::string header, values;
  while (std::getline(snmp, header) && std::getline(snmp, values)) {
    if (header.rfind("Udp:", 0) != 0) continue;
    std::istringstream names(header), numbers(values);
    std::string name, number;
    while (names >> name && numbers >> number) {
      if (name == "OutDatagrams") return std::stoull(number);
    }
  }
  return std::nullopt;
}

// Fast DDS shared-memory files this process has mapped, by kind.
struct SharedMemoryMaps {
  std::size_t datasharing_segments = 0;    // /dev/shm/fast_datasharing_*
  std::size_t shm_transport_segments = 0;  // /dev/shm/fastrtps_* (not the _el lock files)
};

SharedMemoryMaps shared_memory_maps() {
  std::ifstream maps("/proc/self/maps");
  std::set<std::string> datasharing, transport;
  for (std::string line; std::getline(maps, line);) {
    const auto at = line.find("/dev/shm/");
    if (at == std::string::npos) continue;
    const std::string name = line.substr(at + 9);
    if (name.rfind("fast_datasharing_", 0) == 0) datasharing.insert(name);
    if (name.rfind("fastrtps_", 0) == 0 && name.find("_el") == std::string::npos)
      transport.insert(name);
  }
  return {datasharing.size(), transport.size()};
}

// The endpoint profile of a delivery mode. For `transport`, checks that round_trip_qos.xml's
// profile is stream_1khz but for data-sharing (throws std::runtime_error otherwise).
std::string endpoint_profile(exo::dds::DdsContext& context, const Settings& s) {
  const std::string stream = exo::dds::qos::kStream1kHz;
  if (s.delivery == "datasharing") return stream;
  namespace fdds = eprosima::fastdds::dds;
  using eprosima::fastrtps::types::ReturnCode_t;
  fdds::DataWriterQos stream_writer, bench_writer;
  fdds::DataReaderQos stream_reader, bench_reader;
  const auto ok = [](ReturnCode_t code) { return code == ReturnCode_t::RETCODE_OK; };
  auto& publisher = context.publisher();
  auto& subscriber = context.subscriber();
  if (!ok(publisher.get_datawriter_qos_from_profile(stream, stream_writer)) ||
      !ok(publisher.get_datawriter_qos_from_profile(kTransportProfile, bench_writer)) ||
      !ok(subscriber.get_datareader_qos_from_profile(stream, stream_reader)) ||
      !ok(subscriber.get_datareader_qos_from_profile(kTransportProfile, bench_reader))) {
    throw std::runtime_error("profiles " + stream + " / " + kTransportProfile + " missing (" +
                             s.round_trip_qos_file + ")");
  }
  if (bench_writer.data_sharing().kind() != fdds::OFF ||
      bench_reader.data_sharing().kind() != fdds::OFF) {
    throw std::runtime_error(std::string(kTransportProfile) + " must turn data-sharing off");
  }
  bench_writer.data_sharing(stream_writer.data_sharing());
  bench_reader.data_sharing(stream_reader.data_sharing());
  if (!(bench_writer == stream_writer) || !(bench_reader == stream_reader)) {
    throw std::runtime_error(s.round_trip_qos_file + ": " + kTransportProfile +
                             " differs from stream_1khz in more than data-sharing: update it");
  }
  return kTransportProfile;
}

double percentile_us(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return NAN;
  // Nearest rank: the smallest value with at least q of the samples at or below it.
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size(), std::max<std::size_t>(rank, 1)) - 1];
}

bool wait_for_peer(const std::function<bool()>& matched, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (!matched()) {
    if (g_stop || Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

int run_pong(exo::dds::DdsContext& context, const Settings& s) {
  const std::string profile = endpoint_profile(context, s);
  exo::dds::Writer answers(context, exo::dds::topics::kJointCommand.with_profile(profile.c_str()));
  exo::msg::JointCommand answer{};
  // The answer is written on the listener thread that delivered the question: no hand-over in
  // the measured path.
  exo::dds::Reader questions(
      context, exo::dds::topics::kJointState.with_profile(profile.c_str()),
      [&](const exo::msg::JointState& question, const exo::dds::SampleMeta&) {
        answer.sample_index(question.sample_index());
        answers.publish(answer);
      });
  const auto end = Clock::now() + std::chrono::duration<double>(s.duration_s);
  while (!g_stop && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return 0;
}

int run_ping(exo::dds::DdsContext& context, const Settings& s, const std::string& transport) {
  const std::string profile = endpoint_profile(context, s);
  std::mutex mutex;
  std::condition_variable answered;
  std::uint64_t waiting_for = UINT64_MAX;
  Clock::time_point answer_time{};
  bool got = false;
  exo::dds::Writer questions(context, exo::dds::topics::kJointState.with_profile(profile.c_str()));
  exo::dds::Reader answers(context, exo::dds::topics::kJointCommand.with_profile(profile.c_str()),
                           [&](const exo::msg::JointCommand& a, const exo::dds::SampleMeta&) {
                             const auto now = Clock::now();
                             std::lock_guard<std::mutex> lock(mutex);
                             if (a.sample_index() != waiting_for) return;  // a late answer
                             answer_time = now;
                             got = true;
                             answered.notify_one();
                           });
  if (!wait_for_peer([&] { return questions.matched_count() > 0 && answers.matched_count() > 0; },
                     s.match_timeout_s)) {
    std::fprintf(stderr,
                 "bench_dds_round_trip: no pong matched within %.0f s (same --domain and "
                 "--topic-prefix?)\n",
                 s.match_timeout_s);
    return 1;
  }

  exo::msg::JointState question{};
  question.joint_count(4);
  std::vector<double> round_trips_us;
  round_trips_us.reserve(static_cast<std::size_t>(s.duration_s * 1e6 / s.period_us) + 16);
  std::uint64_t lost = 0, warmup_lost = 0, sent = 0;
  std::optional<std::uint64_t> udp_start;
  Clock::time_point measure_start{};
  const auto period = std::chrono::microseconds(s.period_us);
  auto next = Clock::now();
  for (std::uint64_t k = 0; !g_stop; ++k) {
    const bool warmup = k < static_cast<std::uint64_t>(s.warmup_round_trips);
    if (!warmup && k == static_cast<std::uint64_t>(s.warmup_round_trips)) {
      udp_start = udp_out_datagrams();
      measure_start = Clock::now();
    }
    if (!warmup && Clock::now() - measure_start >= std::chrono::duration<double>(s.duration_s))
      break;
    std::unique_lock<std::mutex> lock(mutex);
    waiting_for = k;
    got = false;
    question.sample_index(k);
    const auto sent_at = Clock::now();
    lock.unlock();
    questions.publish(question);
    lock.lock();
    const bool ok =
        answered.wait_for(lock, std::chrono::milliseconds(s.timeout_ms), [&] { return got; });
    waiting_for = UINT64_MAX;
    const auto rtt = answer_time - sent_at;
    lock.unlock();
    if (!warmup) {
      ++sent;
      if (ok) {
        round_trips_us.push_back(std::chrono::duration<double, std::micro>(rtt).count());
      } else {
        ++lost;
      }
    } else if (!ok) {
      ++warmup_lost;
    }
    next += period;
    const auto now = Clock::now();
    if (next < now) next = now;  // a late answer does not cause a burst of catch-up questions
    std::this_thread::sleep_until(next);
  }
  const auto udp_end = udp_out_datagrams();
  const SharedMemoryMaps maps = shared_memory_maps();
  const double measured_s = std::chrono::duration<double>(Clock::now() - measure_start).count();

  std::sort(round_trips_us.begin(), round_trips_us.end());
  double mean = 0.0;
  for (double v : round_trips_us) mean += v;
  mean = round_trips_us.empty() ? NAN : mean / static_cast<double>(round_trips_us.size());
  nlohmann::json j;
  j["transport"] = transport;
  j["delivery"] = s.delivery;
  j["endpoint_profile"] = profile;
  j["mapped_datasharing_segments"] = maps.datasharing_segments;
  j["mapped_shm_transport_segments"] = maps.shm_transport_segments;
  j["period_us"] = s.period_us;
  j["measured_s"] = measured_s;
  j["round_trips"] = sent;
  j["answered"] = round_trips_us.size();
  j["lost"] = lost;
  j["warmup_lost"] = warmup_lost;
  j["median_us"] = percentile_us(round_trips_us, 0.5);
  j["p99_us"] = percentile_us(round_trips_us, 0.99);
  j["p999_us"] = percentile_us(round_trips_us, 0.999);
  j["max_us"] = round_trips_us.empty() ? NAN : round_trips_us.back();
  j["mean_us"] = mean;
  if (udp_start && udp_end) {
    j["udp_out_datagrams"] = *udp_end - *udp_start;
    j["udp_out_datagrams_per_round_trip"] =
        sent ? static_cast<double>(*udp_end - *udp_start) / static_cast<double>(sent) : NAN;
  } else {
    j["udp_out_datagrams"] = nullptr;
    j["udp_out_datagrams_per_round_trip"] = nullptr;
  }
  if (s.json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::printf(
        "%s: %zu round trips (%lu lost): median %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us\n",
        transport.c_str(), round_trips_us.size(), static_cast<unsigned long>(lost),
        j["median_us"].get<double>(), j["p99_us"].get<double>(), j["p999_us"].get<double>(),
        j["max_us"].get<double>());
  }
  return round_trips_us.empty() ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  exo::service::ServiceOptions options(
      "bench_dds_round_trip",
      "DDS round trip between two processes (ping and pong) on the cluster's types and QoS.");
  options.add("role", s.role, "ping (measures) or pong (answers)")
      ->check(CLI::IsMember({"ping", "pong"}));
  options
      .add("delivery", s.delivery,
           "datasharing (stream_1khz as the cluster has it) or transport (data-sharing off: the "
           "participant's transport carries the samples)")
      ->check(CLI::IsMember({"datasharing", "transport"}));
  options.add("round_trip_qos_file", s.round_trip_qos_file,
              "the XML with the round_trip_* profiles (loaded before the QoS file)");
  options
      .add("duration_s", s.duration_s,
           "ping: seconds measured (after the warm-up); pong: seconds it answers")
      ->check(CLI::Range(0.1, 3600.0));
  options
      .add("period_us", s.period_us, "ping: one question per this many us (1000: the control rate)")
      ->check(CLI::Range(50, 1000000));
  options
      .add("warmup_round_trips", s.warmup_round_trips,
           "ping: round trips not measured at the start")
      ->check(CLI::Range(0, 100000));
  options.add("timeout_ms", s.timeout_ms, "ping: an answer later than this counts as lost")
      ->check(CLI::Range(1, 10000));
  options.add_flag("json", s.json, "ping: one JSON object on stdout");
  if (!options.parse(argc, argv)) return options.exit_code();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto& common = options.common();
    // Before the context loads the QoS file, so that its participant profile can be chosen.
    exo::dds::load_qos_file(s.round_trip_qos_file);
    exo::dds::DdsContextConfig config = common.dds_config("bench-" + s.role);
    config.security.role = "bench";  // both ends: deploy/security/roles (unless --insecure)
    exo::dds::DdsContext context(config);
    return s.role == "pong" ? run_pong(context, s) : run_ping(context, s, common.transport);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dds_round_trip: %s\n", e.what());
    return exo::service::kExitConfig;
  }
}
