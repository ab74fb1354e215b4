#include "dds/endpoint.hpp"

#include <cstring>

#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

namespace exo::dds::detail {
namespace fdds = eprosima::fastdds::dds;

namespace {

std::string profile_error(const char* kind, const std::string& profile, const DdsContext& context) {
  return std::string("DDS ") + kind + " profile '" + profile + "' is not defined in QoS file '" +
         context.config().qos_file +
         "' (expected one of stream_1khz, policy, config, status, batch)";
}

WriterId writer_id_of(const fdds::InstanceHandle_t& handle) {
  WriterId id{};
  std::memcpy(id.data(), handle.value, id.size());
  return id;
}

WriterId writer_id_of(const fdds::SampleInfo& info) { return writer_id_of(info.publication_handle); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// WriterCore

WriterCore::WriterCore(DdsContext& context, const std::string& topic_name,
                       const fdds::TypeSupport& type, const std::string& qos_profile)
    : state_(context.state()) {
  fdds::Topic& topic = context.topic(topic_name, type);
  std::lock_guard<std::mutex> lock(state_->mutex);
  fdds::DataWriterQos qos;
  if (state_->publisher->get_datawriter_qos_from_profile(qos_profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError(profile_error("data_writer", qos_profile, context));
  }
  writer_ = state_->publisher->create_datawriter(&topic, qos, this, fdds::StatusMask::all());
  if (writer_ == nullptr) {
    throw DdsError("cannot create DDS writer on '" + topic.get_name() + "' with profile '" +
                   qos_profile + "' (inconsistent QoS? see the Fast DDS log)");
  }
}

WriterCore::~WriterCore() {
  std::lock_guard<std::mutex> lock(state_->mutex);
  // After the context is gone, the participant already deleted this writer.
  if (state_->alive.load() && writer_ != nullptr) state_->publisher->delete_datawriter(writer_);
}

bool WriterCore::write(void* sample) noexcept {
  // Fast DDS does not modify the sample; its API just takes void*.
  const bool ok = state_->alive.load(std::memory_order_acquire) && writer_->write(sample);
  (ok ? written_ : write_failures_).fetch_add(1, std::memory_order_relaxed);
  return ok;
}

WriterCounters WriterCore::counters() const noexcept {
  WriterCounters counters;
  counters.written = written_.load();
  counters.write_failures = write_failures_.load();
  counters.deadline_missed = deadline_missed_.load();
  counters.liveliness_lost = liveliness_lost_.load();
  counters.incompatible_qos = incompatible_qos_.load();
  counters.matched_subscriptions = matched_.load();
  return counters;
}

void WriterCore::on_publication_matched(fdds::DataWriter*,
                                        const fdds::PublicationMatchedStatus& status) {
  matched_.store(status.current_count);
}

void WriterCore::on_offered_deadline_missed(fdds::DataWriter*,
                                            const fdds::OfferedDeadlineMissedStatus& status) {
  deadline_missed_.fetch_add(static_cast<std::uint64_t>(status.total_count_change));
}

void WriterCore::on_offered_incompatible_qos(fdds::DataWriter*,
                                             const fdds::OfferedIncompatibleQosStatus& status) {
  incompatible_qos_.fetch_add(static_cast<std::uint64_t>(status.total_count_change));
}

void WriterCore::on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus& status) {
  liveliness_lost_.fetch_add(static_cast<std::uint64_t>(status.total_count_change));
}

// ---------------------------------------------------------------------------------------------
// ReaderCore

ReaderCore::ReaderCore(DdsContext& context, const std::string& topic_name,
                       const fdds::TypeSupport& type, const std::string& qos_profile,
                       SequenceOf sequence_of, SampleCallback callback, void* scratch)
    : state_(context.state()),
      sequence_of_(sequence_of),
      callback_(std::move(callback)),
      scratch_(scratch) {
  fdds::Topic& topic = context.topic(topic_name, type);
  std::lock_guard<std::mutex> lock(state_->mutex);
  fdds::DataReaderQos qos;
  if (state_->subscriber->get_datareader_qos_from_profile(qos_profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError(profile_error("data_reader", qos_profile, context));
  }
  // Without a callback, data stays in the reader until take(): no listener call per sample.
  fdds::StatusMask mask = fdds::StatusMask::all();
  if (!callback_) mask >> fdds::StatusMask::data_available();
  reader_ = state_->subscriber->create_datareader(&topic, qos, this, mask);
  if (reader_ == nullptr) {
    throw DdsError("cannot create DDS reader on '" + topic.get_name() + "' with profile '" +
                   qos_profile + "' (inconsistent QoS? see the Fast DDS log)");
  }
}

ReaderCore::~ReaderCore() {
  std::lock_guard<std::mutex> lock(state_->mutex);
  if (state_->alive.load() && reader_ != nullptr) {
    // Deleting the reader first stops its listener (Fast DDS waits for a running callback).
    state_->subscriber->delete_datareader(reader_);
  }
}

bool ReaderCore::take_next(void* sample, SampleMeta* meta) noexcept {
  return take_next_from(*reader_, sample, meta);
}

bool ReaderCore::take_next_from(fdds::DataReader& reader, void* sample, SampleMeta* meta) noexcept {
  if (!state_->alive.load(std::memory_order_acquire)) return false;
  fdds::SampleInfo info;
  while (reader.take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;  // dispose/unregister notifications carry no sample
    received_.fetch_add(1, std::memory_order_relaxed);
    SampleMeta observed;
    observed.writer = writer_id_of(info);
    if (sequence_of_ != nullptr) {
      const SequenceObservation seen = sequence_tracker_.observe(observed.writer, sequence_of_(sample));
      observed.lost_before = seen.lost;
      observed.reordered = seen.reordered;
      if (seen.lost != 0) lost_.fetch_add(seen.lost, std::memory_order_relaxed);
      if (seen.reordered) reordered_.fetch_add(1, std::memory_order_relaxed);
    }
    if (meta != nullptr) *meta = observed;
    return true;
  }
  return false;
}

bool ReaderCore::take_newest(void* sample, SampleMeta* meta) noexcept {
  bool any = false;
  // Each older sample is still counted (received, gaps) before the next overwrites it.
  while (take_next(sample, meta)) any = true;
  return any;
}

ReaderCounters ReaderCore::counters() const noexcept {
  ReaderCounters counters;
  counters.received = received_.load();
  counters.lost = lost_.load();
  counters.reordered = reordered_.load();
  counters.dds_samples_lost = dds_samples_lost_.load();
  counters.deadline_missed = deadline_missed_.load();
  counters.liveliness_lost = liveliness_lost_.load();
  counters.liveliness_regained = liveliness_regained_.load();
  counters.incompatible_qos = incompatible_qos_.load();
  counters.alive_writers = alive_writers_.load();
  counters.matched_publications = matched_.load();
  return counters;
}

void ReaderCore::on_data_available(fdds::DataReader* reader) {
  // The listener's own reader, not reader_: this can run before the constructor has stored it
  // (a transient-local or intra-process sample delivered during create_datareader(); TSan found
  // the constructor's write of reader_ racing this read).
  if (reader == nullptr) return;
  SampleMeta meta;
  while (take_next_from(*reader, scratch_, &meta)) callback_(scratch_, meta);
}

void ReaderCore::on_subscription_matched(fdds::DataReader*,
                                         const fdds::SubscriptionMatchedStatus& status) {
  matched_.store(status.current_count);
  note_writer(writer_id_of(status.last_publication_handle), status.current_count_change, 0);
}

void ReaderCore::note_writer(const WriterId& id, int matched_change, int alive_change) {
  std::lock_guard<std::mutex> lock(writers_mutex_);
  KnownWriter* entry = nullptr;
  for (std::size_t i = 0; i < writer_count_; ++i) {
    if (writers_[i].id == id) entry = &writers_[i];
  }
  if (entry == nullptr) {
    if (matched_change <= 0 && alive_change <= 0) return;  // never known: nothing to forget
    if (writer_count_ == kMaxKnownWriters) {
      // Reuse the slot of a writer that is gone; with none, presence becomes unknown.
      for (std::size_t i = 0; i < writer_count_ && entry == nullptr; ++i) {
        if (!writers_[i].matched || writers_[i].not_alive) entry = &writers_[i];
      }
      if (entry == nullptr) {
        writers_overflowed_ = true;
        return;
      }
    } else {
      entry = &writers_[writer_count_++];
    }
    *entry = KnownWriter{id, false, false};
  }
  if (matched_change > 0) entry->matched = true;
  if (matched_change < 0) entry->matched = false;
  if (alive_change > 0) entry->not_alive = false;
  if (alive_change < 0) entry->not_alive = true;
}

WriterPresence ReaderCore::writer_presence(const WriterId& writer) const noexcept {
  std::unique_lock<std::mutex> lock(writers_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return WriterPresence::kUnknown;
  for (std::size_t i = 0; i < writer_count_; ++i) {
    if (writers_[i].id == writer) {
      return writers_[i].matched && !writers_[i].not_alive ? WriterPresence::kPresent
                                                           : WriterPresence::kGone;
    }
  }
  // A writer we never saw match (or forgot after it went): gone, unless the table overflowed.
  return writers_overflowed_ ? WriterPresence::kUnknown : WriterPresence::kGone;
}

void ReaderCore::on_requested_deadline_missed(fdds::DataReader*,
                                              const fdds::RequestedDeadlineMissedStatus& status) {
  deadline_missed_.fetch_add(static_cast<std::uint64_t>(status.total_count_change));
}

void ReaderCore::on_liveliness_changed(fdds::DataReader*,
                                       const fdds::LivelinessChangedStatus& status) {
  alive_writers_.store(status.alive_count);
  if (status.alive_count_change != 0) {
    note_writer(writer_id_of(status.last_publication_handle), 0, status.alive_count_change);
  }
  // A writer leaving "alive" shows as alive_count_change < 0: its lease expired (it then also
  // counts as not alive) or it was removed (participant gone). Coming back from "not alive"
  // shows as not_alive_count_change < 0 with alive_count_change > 0; a brand-new writer has
  // not_alive_count_change == 0 and is not a "regained" one.
  if (status.alive_count_change < 0) {
    liveliness_lost_.fetch_add(static_cast<std::uint64_t>(-status.alive_count_change));
  }
  if (status.alive_count_change > 0 && status.not_alive_count_change < 0) {
    liveliness_regained_.fetch_add(static_cast<std::uint64_t>(-status.not_alive_count_change));
  }
}

void ReaderCore::on_requested_incompatible_qos(
    fdds::DataReader*, const fdds::RequestedIncompatibleQosStatus& status) {
  incompatible_qos_.fetch_add(static_cast<std::uint64_t>(status.total_count_change));
}

void ReaderCore::on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& status) {
  dds_samples_lost_.fetch_add(static_cast<std::uint64_t>(status.total_count_change));
}

}  // namespace exo::dds::detail
