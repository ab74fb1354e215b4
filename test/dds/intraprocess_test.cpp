// Fast DDS 2.9 delivers between two participants of one process intra-process, which exo-chain
// relies on: the writer hands the sample to the reader inside write(), so the reader's callback
// runs on the writer's thread before write() returns — no shared memory, no UDP, no receive
// thread. (Fast DDS: RTPSDomainImpl::should_intraprocess_between compares the first 8 bytes of
// the GUID prefixes, vendor + host + process, identical for every participant of a process; the
// library setting intraprocess_delivery defaults to FULL; USER_DATA_ONLY, exo-chain's, keeps it for
// the topics.) With intra-process delivery turned off the same endpoints go through data-sharing or
// a transport and the callback runs on a Fast DDS thread: the check tells the two apart.
#include <gtest/gtest.h>

#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>

#include "dds/context.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "dds_test_support.hpp"

namespace exo::dds {
namespace {

using namespace std::chrono_literals;
namespace xml = eprosima::fastrtps::xmlparser;

std::string suite_name() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name();
}

struct CallbackThreads {
  std::mutex mutex;
  std::set<std::thread::id> ids;
  std::atomic<int> samples{0};
  void record() {
    std::lock_guard<std::mutex> lock(mutex);
    ids.insert(std::this_thread::get_id());
    ++samples;
  }
};

// Publishes `count` joint states from this thread; returns how many the reader had seen when
// each write() returned (summed), so a synchronous delivery shows as count * (count + 1) / 2.
int publish_and_count(Writer<msg::JointState, msg::JointStatePubSubType>& writer,
                      CallbackThreads& seen, int count) {
  int seen_at_return = 0;
  msg::JointState state;
  state.joint_count(4);
  for (int i = 0; i < count; ++i) {
    state.sample_index(static_cast<std::uint64_t>(i));
    writer.publish(state);
    seen_at_return += seen.samples.load();
    std::this_thread::sleep_for(2ms);
  }
  return seen_at_return;
}

TEST(DdsIntraProcess, TwoParticipantsOfOneProcessDeliverInTheWritersCall) {
  DdsContext writer_side(test::test_context_config(suite_name(), "intraprocess_writer"));
  DdsContext reader_side(test::test_context_config(suite_name(), "intraprocess_reader"));
  ASSERT_NE(writer_side.participant().guid().guidPrefix,
            reader_side.participant().guid().guidPrefix);
  CallbackThreads seen;
  Reader reader(reader_side, topics::kJointState,
                [&](const msg::JointState&, const SampleMeta&) { seen.record(); });
  Writer writer(writer_side, topics::kJointState);
  ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, 5000ms));
  ASSERT_TRUE(exo::test::wait_for_matched(reader, 1, 5000ms));

  constexpr int kSamples = 50;
  const int seen_at_return = publish_and_count(writer, seen, kSamples);
  EXPECT_EQ(seen.samples.load(), kSamples);
  EXPECT_EQ(seen_at_return, kSamples * (kSamples + 1) / 2);  // each one before write() returned
  std::lock_guard<std::mutex> lock(seen.mutex);
  EXPECT_EQ(seen.ids, std::set<std::thread::id>{std::this_thread::get_id()});
}

// exo-chain's setting (services/chain/main.cpp: discovery and liveliness through the transport,
// since 2.9.1 deadlocks on intra-process liveliness between participants): the topics still go
// intra-process.
TEST(DdsIntraProcessUserDataOnly, TopicsStillDeliverInTheWritersCall) {
  const auto saved = xml::XMLProfileManager::library_settings();
  auto user_data_only = saved;
  user_data_only.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_USER_DATA_ONLY;
  xml::XMLProfileManager::library_settings(user_data_only);
  {
    DdsContext writer_side(test::test_context_config(suite_name(), "user_data_writer"));
    DdsContext reader_side(test::test_context_config(suite_name(), "user_data_reader"));
    CallbackThreads seen;
    Reader reader(reader_side, topics::kJointState,
                  [&](const msg::JointState&, const SampleMeta&) { seen.record(); });
    Writer writer(writer_side, topics::kJointState);
    ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, 5000ms));
    ASSERT_TRUE(exo::test::wait_for_matched(reader, 1, 5000ms));
    constexpr int kSamples = 50;
    EXPECT_EQ(publish_and_count(writer, seen, kSamples), kSamples * (kSamples + 1) / 2);
    std::lock_guard<std::mutex> lock(seen.mutex);
    EXPECT_EQ(seen.ids, std::set<std::thread::id>{std::this_thread::get_id()});
  }
  xml::XMLProfileManager::library_settings(saved);
}

TEST(DdsIntraProcessOff, TheSameEndpointsGoThroughATransportOnAnotherThread) {
  const auto saved = xml::XMLProfileManager::library_settings();
  auto off = saved;
  off.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  xml::XMLProfileManager::library_settings(off);  // read when endpoints match
  {
    DdsContext writer_side(test::test_context_config(suite_name(), "transport_writer"));
    DdsContext reader_side(test::test_context_config(suite_name(), "transport_reader"));
    CallbackThreads seen;
    Reader reader(reader_side, topics::kJointState,
                  [&](const msg::JointState&, const SampleMeta&) { seen.record(); });
    Writer writer(writer_side, topics::kJointState);
    ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, 5000ms));
    ASSERT_TRUE(exo::test::wait_for_matched(reader, 1, 5000ms));
    constexpr int kSamples = 50;
    publish_and_count(writer, seen, kSamples);
    EXPECT_TRUE(exo::test::wait_until([&] { return seen.samples.load() > 0; }, 2000ms));
    std::lock_guard<std::mutex> lock(seen.mutex);
    EXPECT_EQ(seen.ids.count(std::this_thread::get_id()), 0u);
  }
  xml::XMLProfileManager::library_settings(saved);
}

}  // namespace
}  // namespace exo::dds
