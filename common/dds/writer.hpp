#pragma once

// Typed DDS writer: Writer<exo::msg::JointState, exo::msg::JointStatePubSubType>.

#include <cstdint>
#include <string>

#include "dds/context.hpp"
#include "dds/endpoint.hpp"
#include "dds/header.hpp"
#include "dds/topic_spec.hpp"

namespace exo::dds {

// Writes samples of T on "<prefix>/<topic>" with the QoS of a data_writer profile of the QoS
// file (stream_1khz, policy, config, status, batch).
//
// write()/publish() never wait for readers: best-effort writes go out in the call; the reliable
// profiles are KEEP_LAST (a full history drops its oldest sample instead of blocking) with
// max_blocking_time 1 ms for anything else. A failed write returns false and is counted, never
// thrown, so the 1 kHz loop can call it unconditionally. No allocation per write for
// fixed-size types. One thread writes (publish() stamps with a non-atomic sequence counter);
// counters() may be read from any thread.
template <class T, class TPubSub>
class Writer {
 public:
  Writer(DdsContext& context, const std::string& topic, const std::string& qos_profile)
      : type_(new TPubSub()), core_(context, topic, type_, qos_profile) {}
  // The topic's name and profile from the table (dds/topics.hpp).
  Writer(DdsContext& context, const TopicSpec<T, TPubSub>& topic)
      : Writer(context, topic.name, topic.profile) {}

  // Writes the sample as it is (header untouched).
  bool write(const T& sample) noexcept { return core_.write(const_cast<T*>(&sample)); }

  // Stamps the header (CLOCK_MONOTONIC now, next sequence number of this writer), then writes.
  bool publish(T& sample) noexcept {
    stamper_.stamp(sample.header());
    return write(sample);
  }

  // Same with the sensing time given (e.g. the CAN frame's arrival), not "now".
  bool publish(T& sample, std::uint64_t stamp_ns) noexcept {
    stamper_.stamp(sample.header(), stamp_ns);
    return write(sample);
  }

  WriterCounters counters() const noexcept { return core_.counters(); }
  // Readers currently matched (for wait_for_matched and startup checks).
  std::int32_t matched_count() const noexcept { return core_.matched_count(); }
  const HeaderStamper& stamper() const noexcept { return stamper_; }
  eprosima::fastdds::dds::DataWriter& entity() { return core_.entity(); }

 private:
  eprosima::fastdds::dds::TypeSupport type_;
  detail::WriterCore core_;
  HeaderStamper stamper_;
};

template <class T, class TPubSub>
Writer(DdsContext&, const TopicSpec<T, TPubSub>&) -> Writer<T, TPubSub>;

}  // namespace exo::dds
