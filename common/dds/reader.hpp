#pragma once

// Typed DDS reader: Reader<exo::msg::JointState, exo::msg::JointStatePubSubType>.

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

#include "dds/context.hpp"
#include "dds/endpoint.hpp"
#include "dds/topic_spec.hpp"

namespace exo::dds {

// Reads samples of T from "<prefix>/<topic>" with the QoS of a data_reader profile.
//
// Two ways to consume, chosen at construction:
//  - polling (no callback): take() / take_next() from the application thread. Non-blocking,
//    no allocation for fixed-size types (sequences reuse the caller's capacity). Call them from
//    one thread at a time (the gap tracker is not locked).
//  - callback: on_sample(sample, meta) runs on Fast DDS's listener thread for every sample, in
//    order; the sample reference is valid only during the call (it is a preallocated buffer
//    that the next sample overwrites). Keep the callback short and hand data to your own
//    thread through your own synchronisation. take()/take_next() then throw std::logic_error.
// counters() may be read from any thread.
template <class T, class TPubSub>
class Reader {
 public:
  using Callback = std::function<void(const T& sample, const SampleMeta& meta)>;

  Reader(DdsContext& context, const std::string& topic, const std::string& qos_profile,
         Callback on_sample = {})
      : type_(new TPubSub()),
        on_sample_(std::move(on_sample)),
        core_(context, topic, type_, qos_profile, &sequence_of,
              on_sample_ ? detail::ReaderCore::SampleCallback(
                               [this](const void* sample, const SampleMeta& meta) {
                                 on_sample_(*static_cast<const T*>(sample), meta);
                               })
                         : detail::ReaderCore::SampleCallback(),
              &scratch_) {}

  // The topic's name and profile from the table (dds/topics.hpp).
  Reader(DdsContext& context, const TopicSpec<T, TPubSub>& topic, Callback on_sample = {})
      : Reader(context, topic.name, topic.profile, std::move(on_sample)) {}

  // The newest available sample into `newest`; older unread ones are taken too (and counted).
  // False when nothing new arrived (`newest` is then unchanged).
  bool take(T& newest, SampleMeta* meta = nullptr) {
    require_polling();
    return core_.take_newest(&newest, meta);
  }

  // The oldest unread sample, for streams where every sample matters (batches): loop until
  // false.
  bool take_next(T& sample, SampleMeta* meta = nullptr) {
    require_polling();
    return core_.take_next(&sample, meta);
  }

  ReaderCounters counters() const noexcept { return core_.counters(); }
  // Writers currently matched (for wait_for_matched and startup checks).
  std::int32_t matched_count() const noexcept { return core_.matched_count(); }
  // Whether a writer (SampleMeta::writer) is still matched and alive; never blocks.
  WriterPresence writer_presence(const WriterId& writer) const noexcept {
    return core_.writer_presence(writer);
  }
  eprosima::fastdds::dds::DataReader& entity() { return core_.entity(); }

 private:
  static std::uint64_t sequence_of(const void* sample) {
    return static_cast<const T*>(sample)->header().sequence_number();
  }

  void require_polling() const {
    if (core_.has_callback()) {
      throw std::logic_error("exo::dds::Reader: take() on a reader with a callback; the "
                             "callback already takes every sample");
    }
  }

  eprosima::fastdds::dds::TypeSupport type_;
  Callback on_sample_;
  T scratch_{};  // callback mode: each sample is deserialised here (preallocated)
  detail::ReaderCore core_;
};

template <class T, class TPubSub>
Reader(DdsContext&, const TopicSpec<T, TPubSub>&) -> Reader<T, TPubSub>;
template <class T, class TPubSub, class Callback>
Reader(DdsContext&, const TopicSpec<T, TPubSub>&, Callback) -> Reader<T, TPubSub>;

}  // namespace exo::dds
