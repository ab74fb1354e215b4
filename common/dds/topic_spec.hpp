#pragma once
// TopicSpec<T, TPubSub>: a topic's name, its QoS profile and its message type, picked together.
// The table of every topic of the cluster is dds/topics.hpp; Reader and Writer take a TopicSpec:
//   dds::Reader reader(context, topics::kJointState, on_state);   // Reader<JointState, ...>
namespace exo::dds {

template <class T, class TPubSub>
struct TopicSpec {
  using Message = T;
  using PubSubType = TPubSub;
  const char* name;     // "<topic_prefix>/<name>" on the wire
  const char* profile;  // data_writer / data_reader profile of deploy/qos/exo_qos.xml

  // The same topic with another endpoint profile (e.g. a logging reader's deeper history).
  constexpr TopicSpec with_profile(const char* other_profile) const {
    return {name, other_profile};
  }
};

}  // namespace exo::dds
