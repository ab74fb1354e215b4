#include "monitor_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace exo::monitor {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// "left_hip" -> "lh", "rig_joint" -> "rig": short labels for the live line.
std::string short_name(const std::string& joint) {
  if (joint == "rig_joint") return "rig";
  const auto underscore = joint.find('_');
  if (underscore == std::string::npos || underscore + 1 >= joint.size()) return joint;
  return std::string{joint[0], joint[underscore + 1]};
}

}  // namespace

const std::vector<std::string>& monitored_topics() {
  static const std::vector<std::string> topics = {
      "sensor_frame",    "joint_state",       "gait_phase",    "joint_command",
      "transition_batch", "policy_snapshot",  "controller_status", "learner_status",
      "gateway_status",  "estimator_status", "gait_status",   "sim_truth"};
  return topics;
}

std::vector<std::string> joint_names(std::size_t joint_count) {
  if (joint_count == 4) return {"left_hip", "left_knee", "right_hip", "right_knee"};
  if (joint_count == 1) return {"rig_joint"};
  throw std::invalid_argument("monitor: joints must be 1 (1-DOF rig) or 4 (HUALEX), got " +
                              std::to_string(joint_count));
}

// --- DecimatedSeries ---------------------------------------------------------------------------

void DecimatedSeries::add(double x, double y) {
  if (offered_++ % stride_ != 0) return;
  if (capacity_ >= 2 && x_.size() >= capacity_) {
    // Keep every other point and halve the rate of new ones from now on.
    std::size_t kept = 0;
    for (std::size_t i = 0; i < x_.size(); i += 2, ++kept) {
      x_[kept] = x_[i];
      y_[kept] = y_[i];
    }
    x_.resize(kept);
    y_.resize(kept);
    stride_ *= 2;
    offered_ = 1;
  }
  x_.push_back(x);
  y_.push_back(y);
}

// --- TrackingMoments ---------------------------------------------------------------------------

void TrackingMoments::add(double pilot, double exo, double interaction) {
  ++samples;
  const double e = pilot - exo;
  sum_sq_error += e * e;
  const double delta = pilot - pilot_mean;
  pilot_mean += delta / static_cast<double>(samples);
  pilot_m2 += delta * (pilot - pilot_mean);
  sum_sq_interaction += interaction * interaction;
}

void TrackingMoments::merge(const TrackingMoments& other) {
  if (other.samples == 0) return;
  if (samples == 0) {
    *this = other;
    return;
  }
  const double na = static_cast<double>(samples), nb = static_cast<double>(other.samples);
  const double n = na + nb;
  const double delta = other.pilot_mean - pilot_mean;
  pilot_m2 += other.pilot_m2 + delta * delta * na * nb / n;
  pilot_mean += delta * nb / n;
  samples += other.samples;
  sum_sq_error += other.sum_sq_error;
  sum_sq_interaction += other.sum_sq_interaction;
}

double TrackingMoments::mse() const {
  return samples == 0 ? kNaN : sum_sq_error / static_cast<double>(samples);
}

double TrackingMoments::nmse() const {
  if (samples == 0 || !(pilot_m2 > 0.0)) return kNaN;
  return sum_sq_error / pilot_m2;  // (sse / n) / (m2 / n)
}

double TrackingMoments::rms_interaction() const {
  return samples == 0 ? kNaN : std::sqrt(sum_sq_interaction / static_cast<double>(samples));
}

// --- MonitorCore -------------------------------------------------------------------------------

MonitorCore::MonitorCore(const MonitorConfig& config)
    : config_(config), joint_names_(joint_names(config.joint_count)) {
  if (config_.tracking_decimation == 0 || config_.half_block_samples == 0) {
    throw std::invalid_argument("monitor: tracking_decimation and half_block_samples must be > 0");
  }
  if (!(config_.sample_period_s > 0.0)) {
    throw std::invalid_argument("monitor: sample_period_s must be > 0");
  }
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    pilot_plot_[j] = DecimatedSeries(config_.max_plot_points);
    exo_plot_[j] = DecimatedSeries(config_.max_plot_points);
    interaction_plot_[j] = DecimatedSeries(config_.max_plot_points);
    alpha_plot_[j] = DecimatedSeries(config_.max_plot_points);
    p_plot_[j] = DecimatedSeries(config_.max_plot_points);
    d_plot_[j] = DecimatedSeries(config_.max_plot_points);
  }
  left_phase_plot_ = DecimatedSeries(config_.max_plot_points);
  miss_rate_plot_ = DecimatedSeries(config_.max_plot_points);
  right_phase_plot_ = DecimatedSeries(config_.max_plot_points);
  if (config_.fallback_cycle_samples == 0) {
    throw std::invalid_argument("monitor: fallback_cycle_samples must be > 0");
  }
  recent_.reserve(config_.recent_points + 1);
  for (const auto& topic : monitored_topics()) topics_[topic] = TopicCounters{};
}

bool MonitorCore::add_sim_truth(const SimTruthSample& s) {
  if (truth_started_ && s.sample_index <= last_index_) {
    ++truth_repeated_;
    return false;
  }
  if (!truth_started_) {
    truth_started_ = true;
    first_index_ = s.sample_index;
  }
  last_index_ = s.sample_index;
  ++truth_samples_;
  last_truth_ = s;
  if (s.joint_count != config_.joint_count) ++truth_joint_count_mismatches_;
  const std::size_t joints = std::min<std::size_t>(s.joint_count, config_.joint_count);

  const std::size_t block =
      static_cast<std::size_t>((s.sample_index - first_index_) / config_.half_block_samples);
  if (blocks_.size() <= block) blocks_.resize(block + 1);
  for (std::size_t j = 0; j < joints; ++j) {
    tracking_[j].add(s.pilot_position_rad[j], s.exo_position_rad[j], s.interaction_torque_nm[j],
                     0.0);
    blocks_[block][j].add(s.pilot_position_rad[j], s.exo_position_rad[j],
                          s.interaction_torque_nm[j]);
  }
  if (s.sample_index % config_.tracking_decimation != 0) return false;
  const double t = static_cast<double>(s.sample_index) * config_.sample_period_s;
  for (std::size_t j = 0; j < joints; ++j) {
    pilot_plot_[j].add(t, s.pilot_position_rad[j]);
    exo_plot_[j].add(t, s.exo_position_rad[j]);
    interaction_plot_[j].add(t, s.interaction_torque_nm[j]);
  }
  if (config_.recent_points > 0) {
    RecentPoint point;
    point.time_s = t;
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      point.tracking_error_rad[j] = j < joints ? s.pilot_position_rad[j] - s.exo_position_rad[j] : kNaN;
      point.interaction_torque_nm[j] = j < joints ? s.interaction_torque_nm[j] : kNaN;
    }
    if (recent_.size() >= config_.recent_points) recent_.erase(recent_.begin());
    recent_.push_back(point);
  }
  return true;
}

std::vector<CycleRms> MonitorCore::cycle_rms() const {
  std::vector<CycleRms> cycles;
  if (!truth_started_) return cycles;
  // Cycle boundaries as sample indices; statistics come from the blocks (exact to a block).
  std::vector<std::uint64_t> bounds;
  if (!heel_strikes_.empty()) {
    for (const std::uint64_t strike : heel_strikes_) {
      if (strike >= first_index_ && strike <= last_index_) bounds.push_back(strike);
    }
  } else {
    for (std::uint64_t b = first_index_; b <= last_index_; b += config_.fallback_cycle_samples) {
      bounds.push_back(b);
    }
  }
  const std::uint64_t block = config_.half_block_samples;
  for (std::size_t c = 0; c + 1 < bounds.size(); ++c) {
    const std::uint64_t from = (bounds[c] - first_index_) / block;
    const std::uint64_t to = (bounds[c + 1] - first_index_) / block;  // exclusive
    if (to <= from) continue;
    CycleRms cycle;
    cycle.start_s = static_cast<double>(bounds[c]) * config_.sample_period_s;
    cycle.end_s = static_cast<double>(bounds[c + 1]) * config_.sample_period_s;
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      TrackingMoments moments;
      for (std::uint64_t b = from; b < to && b < blocks_.size(); ++b) moments.merge(blocks_[b][j]);
      const bool joint = j < config_.joint_count && moments.samples > 0;
      cycle.tracking_error_rad[j] = joint ? std::sqrt(moments.mse()) : kNaN;
      cycle.interaction_torque_nm[j] = joint ? moments.rms_interaction() : kNaN;
    }
    cycles.push_back(cycle);
  }
  return cycles;
}

void MonitorCore::add_gait_phase(const GaitPhaseSample& s) {
  ++gait_phases_;
  // A left heel strike: the left leg enters stance from swing (unknown -> stance is the start of
  // classification, not a strike).
  if (s.left == LegPhase::kStance && last_left_phase_ == LegPhase::kSwing &&
      (heel_strikes_.empty() || s.sample_index > heel_strikes_.back())) {
    heel_strikes_.push_back(s.sample_index);
  }
  last_left_phase_ = s.left;
  if (s.sample_index % config_.tracking_decimation != 0) return;
  const double t = static_cast<double>(s.sample_index) * config_.sample_period_s;
  left_phase_plot_.add(t, static_cast<double>(s.left));
  right_phase_plot_.add(t, static_cast<double>(s.right));
}

double MonitorCore::topic_age_s(const std::string& topic, double time_s) const {
  const auto it = topic_alive_s_.find(topic);
  return it == topic_alive_s_.end() ? kNaN : time_s - it->second;
}

TrackingMoments MonitorCore::half(std::size_t joint, bool first) const {
  TrackingMoments result;
  if (!truth_started_) return result;
  const std::uint64_t span = last_index_ - first_index_ + 1;
  const std::uint64_t mid_offset = span / 2;  // first half: offsets [0, mid_offset)
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const bool in_first = static_cast<std::uint64_t>(b) * config_.half_block_samples < mid_offset;
    if (in_first == first) result.merge(blocks_[b][joint]);
  }
  return result;
}

TrackingMoments MonitorCore::first_half(std::size_t joint) const { return half(joint, true); }
TrackingMoments MonitorCore::second_half(std::size_t joint) const { return half(joint, false); }

void MonitorCore::add_joint_command(const JointCommandSample& s) {
  ++commands_;
  const std::size_t joints = std::min<std::size_t>(s.joint_count, config_.joint_count);
  for (std::size_t j = 0; j < joints; ++j) {
    if (std::isfinite(s.torque_nm[j])) {
      max_command_torque_[j] = std::max(max_command_torque_[j], std::abs(s.torque_nm[j]));
    }
    last_gains_[j] = s.gains[j];
  }
  if (s.sample_index % config_.tracking_decimation != 0) return;
  const double t = static_cast<double>(s.sample_index) * config_.sample_period_s;
  for (std::size_t j = 0; j < joints; ++j) {
    alpha_plot_[j].add(t, s.gains[j].alpha);
    p_plot_[j].add(t, s.gains[j].p);
    d_plot_[j].add(t, s.gains[j].d);
  }
}

void MonitorCore::add_controller_status(const ControllerStatusSample& status) {
  ++controller_statuses_;
  const bool period_valid = status.loop_period_mean_us > 0.0 && std::isfinite(status.loop_period_mean_us);
  if (period_valid) {
    rate_sum_hz_ += 1e6 / status.loop_period_mean_us;
    ++rate_count_;
  }
  if (last_controller_ && period_valid && status.stamp_ns > last_controller_->stamp_ns) {
    const double elapsed_s = 1e-9 * static_cast<double>(status.stamp_ns - last_controller_->stamp_ns);
    // Misses are counted in nominal samples (a 3 ms gap misses 2), so they are a share of the
    // nominal samples in the interval, not of the loop periods that did happen (that share
    // exceeds 100 % when the loop runs slower than half its rate).
    elapsed_periods_ += elapsed_s / config_.sample_period_s;
    const std::uint64_t before = last_controller_->deadline_misses;
    const double increment = static_cast<double>(
        status.deadline_misses >= before ? status.deadline_misses - before : status.deadline_misses);
    miss_increments_ += increment;
    miss_rate_plot_.add(status.time_s, increment / elapsed_s);
  }
  if (status.learned_policy && !first_learned_time_s_) first_learned_time_s_ = status.time_s;
  last_controller_ = status;
}

void MonitorCore::add_learner_status(const LearnerStatusSample& status) { last_learner_ = status; }

void MonitorCore::add_gateway_status(const GatewayStatusSample& status) {
  if (std::isfinite(status.bus_load_percent)) {
    bus_load_sum_ += status.bus_load_percent;
    ++bus_load_count_;
    max_bus_load_ = std::isnan(max_bus_load_) ? status.bus_load_percent
                                              : std::max(max_bus_load_, status.bus_load_percent);
  }
  last_gateway_ = status;
}

void MonitorCore::add_policy_snapshot(const PolicySnapshotSample& snapshot) {
  ++snapshots_;
  last_snapshot_version_ = snapshot.version;
}

void MonitorCore::set_topic_counters(const std::string& topic, const TopicCounters& counters) {
  topics_[topic] = counters;
}

void MonitorCore::set_topic_counters(const std::string& topic, const TopicCounters& counters,
                                     double time_s) {
  const auto it = topics_.find(topic);
  const std::uint64_t before = it == topics_.end() ? 0 : it->second.received;
  if (counters.received > before) topic_alive_s_[topic] = time_s;
  topics_[topic] = counters;
}

double MonitorCore::controller_rate_hz() const {
  return rate_count_ == 0 ? kNaN : rate_sum_hz_ / static_cast<double>(rate_count_);
}

double MonitorCore::e2e_latency_quantile_us(double q) const {
  if (!last_gateway_ || metrics::latency_samples(last_gateway_->latency_histogram) == 0) return kNaN;
  const auto max_ns = static_cast<std::uint64_t>(last_gateway_->latency_max_us * 1e3 + 0.5);
  return metrics::latency_quantile_ns(last_gateway_->latency_histogram, q, max_ns) * 1e-3;
}

double MonitorCore::cycles_without_command_percent() const {
  if (!last_gateway_ || last_gateway_->cycles_since_first_command == 0) return kNaN;
  return 100.0 * static_cast<double>(last_gateway_->cycles_without_command) /
         static_cast<double>(last_gateway_->cycles_since_first_command);
}

double MonitorCore::deadline_miss_percent() const {
  return elapsed_periods_ > 0.0 ? 100.0 * miss_increments_ / elapsed_periods_ : kNaN;
}

double MonitorCore::mean_bus_load_percent() const {
  return bus_load_count_ == 0 ? kNaN : bus_load_sum_ / static_cast<double>(bus_load_count_);
}

std::optional<std::uint64_t> MonitorCore::policy_version_last() const {
  if (last_controller_) return last_controller_->policy_version;
  return last_snapshot_version_;
}

std::uint64_t MonitorCore::total_messages_lost() const {
  std::uint64_t total = 0;
  for (const auto& [topic, c] : topics_) total += c.lost;
  return total;
}

const StatusPoint& MonitorCore::sample_status(double time_s) {
  StatusPoint p;
  p.time_s = time_s;
  if (last_controller_) {
    if (last_controller_->loop_period_mean_us > 0.0) {
      p.controller_rate_hz = 1e6 / last_controller_->loop_period_mean_us;
    }
    p.loop_period_mean_us = last_controller_->loop_period_mean_us;
    p.loop_jitter_us = last_controller_->loop_jitter_us;
    p.deadline_misses = static_cast<double>(last_controller_->deadline_misses);
    p.controller_policy_version = static_cast<double>(last_controller_->policy_version);
  }
  p.deadline_miss_percent = deadline_miss_percent();
  if (last_snapshot_version_) p.snapshot_policy_version = static_cast<double>(*last_snapshot_version_);
  if (last_learner_) {
    p.actor_loss = last_learner_->actor_loss;
    p.critic_loss = last_learner_->critic_loss;
    p.learner_updates = static_cast<double>(last_learner_->updates);
  }
  if (last_gateway_) {
    p.bus_load_percent = last_gateway_->bus_load_percent;
    p.frames_rejected = static_cast<double>(last_gateway_->frames_rejected);
    // The interval since the previous point: histogram and counter differences.
    const GatewayStatusSample before = gateway_at_last_point_.value_or(GatewayStatusSample{});
    metrics::LatencyHistogram interval{};
    for (std::size_t bin = 0; bin < metrics::kLatencyBins; ++bin) {
      const std::uint32_t now_count = last_gateway_->latency_histogram[bin];
      const std::uint32_t then_count = before.latency_histogram[bin];
      interval[bin] = now_count >= then_count ? now_count - then_count : now_count;  // restarted
    }
    if (metrics::latency_samples(interval) > 0) {
      const auto max_ns = static_cast<std::uint64_t>(last_gateway_->latency_max_us * 1e3);
      p.e2e_latency_median_us = metrics::latency_quantile_ns(interval, 0.5, max_ns) * 1e-3;
      p.e2e_latency_p99_us = metrics::latency_quantile_ns(interval, 0.99, max_ns) * 1e-3;
    }
    if (last_gateway_->cycles_since_first_command > before.cycles_since_first_command) {
      p.cycles_without_command_percent =
          100.0 *
          static_cast<double>(last_gateway_->cycles_without_command - before.cycles_without_command) /
          static_cast<double>(last_gateway_->cycles_since_first_command -
                              before.cycles_since_first_command);
    }
    gateway_at_last_point_ = last_gateway_;
  }
  p.messages_lost = static_cast<double>(total_messages_lost());
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    p.nmse[j] = j < config_.joint_count ? tracking_[j].summary().nmse : kNaN;
  }
  status_series_.push_back(p);
  return status_series_.back();
}

std::string MonitorCore::live_line(double time_s) const {
  char buffer[128];
  std::string line;
  std::snprintf(buffer, sizeof buffer, "t=%.0fs", time_s);
  line += buffer;
  const double rate = last_controller_ && last_controller_->loop_period_mean_us > 0.0
                          ? 1e6 / last_controller_->loop_period_mean_us
                          : kNaN;
  if (std::isnan(rate)) {
    line += " ctrl --";
  } else {
    std::snprintf(buffer, sizeof buffer, " ctrl %.1fHz jit %.1fus", rate,
                  last_controller_->loop_jitter_us);
    line += buffer;
  }
  const double miss = deadline_miss_percent();
  if (!std::isnan(miss)) {
    std::snprintf(buffer, sizeof buffer, " miss %.2f%%", miss);
    line += buffer;
  }
  line += " nMSE";
  for (std::size_t j = 0; j < config_.joint_count; ++j) {
    const double nmse = tracking_[j].summary().nmse;
    if (std::isnan(nmse)) {
      std::snprintf(buffer, sizeof buffer, " %s --", short_name(joint_names_[j]).c_str());
    } else {
      std::snprintf(buffer, sizeof buffer, " %s %.4f", short_name(joint_names_[j]).c_str(), nmse);
    }
    line += buffer;
  }
  // RMS interaction torque so far, 3 significant digits and the unit (the JSON has the rest).
  line += " tau_rms";
  for (std::size_t j = 0; j < config_.joint_count; ++j) {
    const auto summary = tracking_[j].summary();
    if (summary.samples == 0) {
      std::snprintf(buffer, sizeof buffer, " %s --", short_name(joint_names_[j]).c_str());
    } else {
      std::snprintf(buffer, sizeof buffer, " %s %.3g", short_name(joint_names_[j]).c_str(),
                    summary.rms_interaction_torque_nm);
    }
    line += buffer;
  }
  line += " N m";
  if (const auto version = policy_version_last()) {
    const bool learned = last_controller_ && last_controller_->learned_policy;
    std::snprintf(buffer, sizeof buffer, " policy v%llu%s",
                  static_cast<unsigned long long>(*version),
                  last_controller_ ? (learned ? " learned" : " default") : "");
    line += buffer;
  } else {
    line += " policy --";
  }
  if (last_gateway_) {
    std::snprintf(buffer, sizeof buffer, " bus %.0f%%", last_gateway_->bus_load_percent);
    line += buffer;
  } else {
    line += " bus --";
  }
  std::snprintf(buffer, sizeof buffer, " lost %llu",
                static_cast<unsigned long long>(total_messages_lost()));
  line += buffer;
  return line;
}

}  // namespace exo::monitor
