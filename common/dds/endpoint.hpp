#pragma once

// Type-independent parts of Writer and Reader (QoS by profile, listeners, counters), so the
// templates in writer.hpp / reader.hpp only add the sample type. Use those, not these.

#include <atomic>
#include <cstdint>
#include <functional>
#include <array>
#include <memory>
#include <mutex>
#include <string>

#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "dds/context.hpp"
#include "dds/sequence_tracker.hpp"
#include "dds/writer_binding.hpp"

namespace eprosima::fastdds::dds {
class DataWriter;
class DataReader;
}  // namespace eprosima::fastdds::dds

namespace exo::dds {

// Snapshot of a writer's counters (each read atomically; together they are approximately
// consistent, which is all a monitor needs).
struct WriterCounters {
  std::uint64_t written = 0;
  std::uint64_t write_failures = 0;  // write() returned false (incl. after the context died)
  std::uint64_t deadline_missed = 0;   // offered deadline missed (we were late)
  std::uint64_t liveliness_lost = 0;   // we failed to assert liveliness in time
  std::uint64_t incompatible_qos = 0;  // readers that could not match because of QoS
  std::int32_t matched_subscriptions = 0;
};

struct ReaderCounters {
  std::uint64_t received = 0;   // valid samples taken
  // Sequence numbers never taken from a writer, whatever the cause: dropped on the network,
  // not sent, or overwritten in a KEEP_LAST history before take() (from header gaps).
  std::uint64_t lost = 0;
  std::uint64_t reordered = 0;         // sequence number at/below the newest from that writer
  std::uint64_t dds_samples_lost = 0;  // what Fast DDS itself reports lost (on_sample_lost)
  std::uint64_t deadline_missed = 0;   // requested deadline missed (a writer went quiet)
  std::uint64_t liveliness_lost = 0;   // writers that stopped being alive (lease or removal)
  std::uint64_t liveliness_regained = 0;  // writers alive again after having been not alive
  std::uint64_t incompatible_qos = 0;
  std::int32_t alive_writers = 0;
  std::int32_t matched_publications = 0;
};

// Per-sample information handed to a Reader callback.
struct SampleMeta {
  std::uint64_t lost_before = 0;  // sequence numbers skipped just before this sample
  bool reordered = false;
  WriterId writer{};  // who wrote it (the DataWriter's GUID as SampleInfo::publication_handle)
};

namespace detail {

class WriterCore final : public eprosima::fastdds::dds::DataWriterListener {
 public:
  WriterCore(DdsContext& context, const std::string& topic_name,
             const eprosima::fastdds::dds::TypeSupport& type, const std::string& qos_profile);
  ~WriterCore() override;
  WriterCore(const WriterCore&) = delete;
  WriterCore& operator=(const WriterCore&) = delete;

  bool write(void* sample) noexcept;
  WriterCounters counters() const noexcept;
  std::int32_t matched_count() const noexcept { return matched_.load(); }
  eprosima::fastdds::dds::DataWriter& entity() { return *writer_; }

  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus&) override;
  void on_offered_deadline_missed(eprosima::fastdds::dds::DataWriter*,
                                  const eprosima::fastdds::dds::OfferedDeadlineMissedStatus&) override;
  void on_offered_incompatible_qos(
      eprosima::fastdds::dds::DataWriter*,
      const eprosima::fastdds::dds::OfferedIncompatibleQosStatus&) override;
  void on_liveliness_lost(eprosima::fastdds::dds::DataWriter*,
                          const eprosima::fastdds::dds::LivelinessLostStatus&) override;

 private:
  std::shared_ptr<ParticipantState> state_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> write_failures_{0};
  std::atomic<std::uint64_t> deadline_missed_{0};
  std::atomic<std::uint64_t> liveliness_lost_{0};
  std::atomic<std::uint64_t> incompatible_qos_{0};
  std::atomic<std::int32_t> matched_{0};
};

class ReaderCore final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  // Called on Fast DDS's thread with a sample deserialised into `scratch`.
  using SampleCallback = std::function<void(const void* sample, const SampleMeta& meta)>;

  // Reads header.sequence_number of a deserialised sample (nullptr: no gap counting).
  using SequenceOf = std::uint64_t (*)(const void* sample);

  // With a callback, `scratch` (owned by the typed Reader, preallocated) receives each sample.
  ReaderCore(DdsContext& context, const std::string& topic_name,
             const eprosima::fastdds::dds::TypeSupport& type, const std::string& qos_profile,
             SequenceOf sequence_of, SampleCallback callback, void* scratch);
  ~ReaderCore() override;
  ReaderCore(const ReaderCore&) = delete;
  ReaderCore& operator=(const ReaderCore&) = delete;

  bool take_next(void* sample, SampleMeta* meta) noexcept;
  bool take_newest(void* sample, SampleMeta* meta) noexcept;
  bool has_callback() const noexcept { return static_cast<bool>(callback_); }
  ReaderCounters counters() const noexcept;
  std::int32_t matched_count() const noexcept { return matched_.load(); }
  eprosima::fastdds::dds::DataReader& entity() { return *reader_; }
  // Whether a writer of this topic is still matched and alive. Never blocks (kUnknown when the
  // DDS thread is updating the table right now, or the writer is not in it and it is full).
  WriterPresence writer_presence(const WriterId& writer) const noexcept;

  void on_data_available(eprosima::fastdds::dds::DataReader*) override;
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus&) override;
  void on_requested_deadline_missed(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::RequestedDeadlineMissedStatus&) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus&) override;
  void on_requested_incompatible_qos(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::RequestedIncompatibleQosStatus&) override;
  void on_sample_lost(eprosima::fastdds::dds::DataReader*,
                      const eprosima::fastdds::dds::SampleLostStatus&) override;

 private:
  // take_next() from `reader`: the listener passes its own, which exists before create_datareader()
  // returns and assigns reader_ (data can arrive, and the listener run, in between).
  bool take_next_from(eprosima::fastdds::dds::DataReader& reader, void* sample, SampleMeta* meta) noexcept;

  std::shared_ptr<ParticipantState> state_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  SequenceOf sequence_of_ = nullptr;
  SampleCallback callback_;
  void* scratch_ = nullptr;
  SequenceTracker sequence_tracker_;  // touched only by the taking thread
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> lost_{0};
  std::atomic<std::uint64_t> reordered_{0};
  std::atomic<std::uint64_t> dds_samples_lost_{0};
  std::atomic<std::uint64_t> deadline_missed_{0};
  std::atomic<std::uint64_t> liveliness_lost_{0};
  std::atomic<std::uint64_t> liveliness_regained_{0};
  std::atomic<std::uint64_t> incompatible_qos_{0};
  std::atomic<std::int32_t> alive_writers_{0};
  std::atomic<std::int32_t> matched_{0};

  // Writers matched (and not declared not-alive), updated by the DDS listener thread.
  struct KnownWriter {
    WriterId id{};
    bool matched = false;
    bool not_alive = false;
  };
  static constexpr std::size_t kMaxKnownWriters = 32;
  void note_writer(const WriterId& id, int matched_change, int alive_change);
  mutable std::mutex writers_mutex_;
  std::array<KnownWriter, kMaxKnownWriters> writers_{};
  std::size_t writer_count_ = 0;
  bool writers_overflowed_ = false;
};

}  // namespace detail
}  // namespace exo::dds
