#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>

#include "learning/byte_codec.hpp"
#include "learning/ddpg_agent.hpp"
#include "learning/policy_snapshot.hpp"
#include "support/allocation_counter.hpp"

namespace exo::learning {
namespace {

// Offsets of the format documented in policy_snapshot.hpp.
constexpr std::size_t kVersionOffset = 4;
constexpr std::size_t kLayerSizesOffset = 24;

// 200 steps of training on random states; a 4-state agent's fourth state is a joint feature
// +-1, alternating like hips and knees.
DdpgAgent trained_agent(DdpgConfig config) {
  DdpgAgent agent(config);
  DeterministicRng environment(2);
  Eigen::VectorXd state(config.state_dim);
  for (int step = 0; step < 200; ++step) {
    state.head<3>() << environment.uniform(-0.5, 0.5), environment.uniform(-3, 3), environment.uniform(-20, 20);
    if (config.state_dim == 4) state[3] = step % 2 == 0 ? -1.0 : 1.0;
    const Eigen::VectorXd action = agent.act(state, true);
    Eigen::VectorXd next = 0.9 * state;
    if (config.state_dim == 4) next[3] = state[3];
    agent.observe(state, action, -std::abs(state[0]) - 0.01 * action[1], next);
    agent.train(1);
  }
  return agent;
}

DdpgAgent trained_agent() {
  DdpgConfig config;
  config.seed = 21;
  return trained_agent(config);
}

// As HUALEX's learner: (theta, theta', theta'', the joint's identity) -> (alpha, P, D).
constexpr double kHipFeature = -1.0, kKneeFeature = 1.0;
DdpgAgent trained_joint_identity_agent() {
  DdpgConfig config;
  config.seed = 21;
  config.state_dim = 4;
  config.state_scale = (Eigen::VectorXd(4) << 0.6, 5.0, 50.0, 1.0).finished();
  return trained_agent(config);
}

// Re-seals a modified blob with a valid CRC, so the test reaches the checks behind the checksum.
void reseal(std::vector<std::uint8_t>& blob) {
  const std::uint32_t crc = crc32(blob.data(), blob.size() - 4);
  for (int i = 0; i < 4; ++i) blob[blob.size() - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
}

// What PolicySnapshot::encode takes, copied from an agent: a test changes one part and encodes.
struct SnapshotParts {
  explicit SnapshotParts(const DdpgAgent& agent)
      : actor(agent.actor()),
        state_scale(agent.config().state_scale),
        action_low(agent.config().action_low),
        action_high(agent.config().action_high) {}
  std::vector<std::uint8_t> encode() const {
    return PolicySnapshot::encode(actor, state_scale, action_low, action_high, 1);
  }
  Mlp actor;
  Eigen::VectorXd state_scale, action_low, action_high;
};

SnapshotErrorReason rejection_reason(const std::vector<std::uint8_t>& blob) {
  try {
    PolicySnapshot::decode(blob);
  } catch (const PolicySnapshotError& error) {
    return error.reason();
  }
  ADD_FAILURE() << "the blob was accepted";
  return SnapshotErrorReason::kInvalidField;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0xCBF43926U);
}

TEST(PolicySnapshot, RoundTripReproducesTheAgentsDeterministicActionsBitForBit) {
  DdpgAgent agent = trained_agent();
  Policy policy = PolicySnapshot::decode(agent.snapshot());
  EXPECT_EQ(policy.policy_version(), static_cast<std::uint64_t>(agent.update_count()));
  EXPECT_EQ(policy.actor().parameters(), agent.actor().parameters());
  EXPECT_EQ(policy.actor().layer_sizes(), agent.actor().layer_sizes());
  DeterministicRng states(8);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d state(states.uniform(-1, 1), states.uniform(-6, 6), states.uniform(-40, 40));
    const Eigen::Vector3d from_policy = policy.act(state);
    const Eigen::VectorXd from_agent = agent.act(state, false);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(from_policy[k], from_agent[k]) << "state " << state.transpose();
    }
  }
}

// The joint identity: a 4-input actor travels in the same format (its layer sizes and 4 state
// scales are in the blob) and acts, given the joint's feature, exactly as the agent does on
// (state, feature) -- what controller::DdpgRlAgent evaluates in process.
TEST(PolicySnapshot, AJointIdentityActorRoundTripsAndActsAsTheAgentWithTheFeatureBitForBit) {
  DdpgAgent agent = trained_joint_identity_agent();
  ASSERT_EQ(agent.config().state_dim, 4);
  Policy policy = PolicySnapshot::decode(agent.snapshot());
  EXPECT_EQ(policy.state_size(), 4);
  EXPECT_TRUE(policy.sees_joint_identity());
  EXPECT_EQ(policy.state_scale(), agent.config().state_scale);
  EXPECT_EQ(policy.actor().parameters(), agent.actor().parameters());
  DeterministicRng states(8);
  int hip_knee_differ = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d state(states.uniform(-1, 1), states.uniform(-6, 6), states.uniform(-40, 40));
    for (const double feature : {kHipFeature, kKneeFeature, 0.25}) {
      const Eigen::Vector3d from_policy = policy.act(state, feature);
      const Eigen::VectorXd from_agent = agent.act((Eigen::VectorXd(4) << state, feature).finished(), false);
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(from_policy[k], from_agent[k]) << "state " << state.transpose() << " feature " << feature;
      }
    }
    hip_knee_differ += policy.act(state, kHipFeature) != policy.act(state, kKneeFeature) ? 1 : 0;
  }
  EXPECT_EQ(hip_knee_differ, 200) << "the feature reaches the actor";
  // Without its feature a 4-input actor cannot act: a programming error, not a silent default.
  EXPECT_THROW(policy.act(Eigen::Vector3d(0.1, 0.2, 0.3)), std::logic_error);
}

TEST(PolicySnapshot, AThreeInputActorIgnoresTheJointFeature) {
  Policy policy = PolicySnapshot::decode(trained_agent().snapshot());
  EXPECT_EQ(policy.state_size(), 3);
  EXPECT_FALSE(policy.sees_joint_identity());
  const Eigen::Vector3d state(0.2, 1.0, -5.0);
  const Eigen::Vector3d without = policy.act(state);
  EXPECT_EQ(policy.act(state, kHipFeature), without);
  EXPECT_EQ(policy.act(state, kKneeFeature), without);
}

TEST(PolicySnapshot, Float32EncodingIsSmallerAndClose) {
  DdpgAgent agent = trained_agent();
  const std::vector<std::uint8_t> single = agent.snapshot(WeightEncoding::kFloat32);
  const std::vector<std::uint8_t> full = agent.snapshot(WeightEncoding::kFloat64);
  EXPECT_EQ(full.size() - single.size(), 4U * static_cast<std::size_t>(agent.actor().parameter_count()));
  Policy policy = PolicySnapshot::decode(single);
  const Eigen::Vector3d state(0.2, 1.0, -5.0);
  const Eigen::Vector3d range = agent.config().action_high - agent.config().action_low;
  const Eigen::Vector3d difference = policy.act(state) - Eigen::Vector3d(agent.act(state, false));
  EXPECT_LT(difference.cwiseQuotient(range).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(PolicySnapshot, PolicyActAllocatesNothing) {
  Policy policy = PolicySnapshot::decode(trained_agent().snapshot());
  Eigen::Vector3d state(0.1, 0.5, -3.0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  exo::test::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    state[0] = 0.001 * i;
    sum += policy.act(state);
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(sum.allFinite());

  Policy joint_identity = PolicySnapshot::decode(trained_joint_identity_agent().snapshot());
  exo::test::AllocationCounter identity_counter;
  for (int i = 0; i < 1000; ++i) {
    state[0] = 0.001 * i;
    sum += joint_identity.act(state, i % 2 == 0 ? kHipFeature : kKneeFeature);
  }
  EXPECT_EQ(identity_counter.count(), 0);
  EXPECT_TRUE(sum.allFinite());
}

TEST(PolicySnapshot, EveryFlippedByteIsRejected) {
  const std::vector<std::uint8_t> blob = trained_agent().snapshot();
  for (std::size_t i = 0; i < blob.size(); ++i) {
    std::vector<std::uint8_t> corrupt = blob;
    corrupt[i] ^= 0x01U;
    EXPECT_THROW(PolicySnapshot::decode(corrupt), PolicySnapshotError) << "flipped byte " << i;
  }
  std::vector<std::uint8_t> weight_flipped = blob;
  weight_flipped[blob.size() - 20] ^= 0x10U;
  EXPECT_EQ(rejection_reason(weight_flipped), SnapshotErrorReason::kChecksumMismatch);
  std::vector<std::uint8_t> magic_flipped = blob;
  magic_flipped[0] = 'X';
  EXPECT_EQ(rejection_reason(magic_flipped), SnapshotErrorReason::kBadMagic);
}

TEST(PolicySnapshot, TruncatedOrPaddedBlobsAreRejected) {
  const std::vector<std::uint8_t> blob = trained_agent().snapshot();
  EXPECT_EQ(rejection_reason(std::vector<std::uint8_t>(blob.begin(), blob.begin() + 10)), SnapshotErrorReason::kTruncated);
  EXPECT_EQ(rejection_reason(std::vector<std::uint8_t>(blob.begin(), blob.end() - 1)), SnapshotErrorReason::kSizeMismatch);
  std::vector<std::uint8_t> padded = blob;
  padded.push_back(0);
  EXPECT_EQ(rejection_reason(padded), SnapshotErrorReason::kSizeMismatch);
  EXPECT_EQ(rejection_reason({}), SnapshotErrorReason::kTruncated);
}

TEST(PolicySnapshot, UnsupportedVersionIsRejectedWithItsNumber) {
  std::vector<std::uint8_t> blob = trained_agent().snapshot();
  blob[kVersionOffset] = 2;
  reseal(blob);
  try {
    PolicySnapshot::decode(blob);
    FAIL() << "version 2 accepted";
  } catch (const PolicySnapshotError& error) {
    EXPECT_EQ(error.reason(), SnapshotErrorReason::kUnsupportedVersion);
    EXPECT_NE(std::string(error.what()).find("version 2"), std::string::npos) << error.what();
  }
}

// 3 inputs (the joint's state) or 4 (and its identity) to 3 actions; anything else is
// kWrongDimensions, with the sizes in the message.
TEST(PolicySnapshot, WrongDimensionsAreRejectedNamingTheSizes) {
  const auto message = [](const std::vector<std::uint8_t>& blob) {
    try {
      PolicySnapshot::decode(blob);
    } catch (const PolicySnapshotError& error) {
      EXPECT_EQ(error.reason(), SnapshotErrorReason::kWrongDimensions) << error.what();
      return std::string(error.what());
    }
    ADD_FAILURE() << "the blob was accepted";
    return std::string();
  };
  for (const int states : {2, 5}) {
    DdpgConfig config;
    config.state_dim = states;
    config.state_scale = Eigen::VectorXd::Ones(states);
    const std::string error = message(DdpgAgent(config).snapshot());
    EXPECT_NE(error.find("maps " + std::to_string(states) + " inputs to 3 outputs"), std::string::npos) << error;
    EXPECT_NE(error.find("3 inputs"), std::string::npos) << error;
    EXPECT_NE(error.find("or 4"), std::string::npos) << error;
  }

  DdpgConfig four_actions;
  four_actions.action_dim = 4;
  four_actions.action_low = Eigen::Vector4d(1, 0, 0, 0);
  four_actions.action_high = Eigen::Vector4d(10, 100, 10, 1);
  const std::string error = message(DdpgAgent(four_actions).snapshot());
  EXPECT_NE(error.find("maps 3 inputs to 4 outputs"), std::string::npos) << error;

  DdpgConfig four_states;  // accepted: the joint identity's layout
  four_states.state_dim = 4;
  four_states.state_scale = Eigen::VectorXd::Ones(4);
  EXPECT_EQ(PolicySnapshot::decode(DdpgAgent(four_states).snapshot()).state_size(), 4);
}

// The 4th state scale is checked like the others.
TEST(PolicySnapshot, AJointIdentityActorsFeatureScaleIsChecked) {
  SnapshotParts parts(trained_joint_identity_agent());
  parts.state_scale[3] = 1e-9;
  EXPECT_EQ(rejection_reason(parts.encode()), SnapshotErrorReason::kInvalidField);
}

TEST(PolicySnapshot, InconsistentLayerSizesAreASizeMismatch) {
  std::vector<std::uint8_t> blob = trained_agent().snapshot();
  // First hidden layer 32 -> 31: the stored parameter count no longer fits the layer sizes.
  blob[kLayerSizesOffset + 4] = 31;
  reseal(blob);
  EXPECT_EQ(rejection_reason(blob), SnapshotErrorReason::kSizeMismatch);
}

TEST(PolicySnapshot, NonFiniteWeightsAreRejected) {
  SnapshotParts parts(trained_agent());
  parts.actor.mutable_parameters()[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(rejection_reason(parts.encode()), SnapshotErrorReason::kNonFiniteWeights);
}

TEST(PolicySnapshot, AlphaBelowOneAndBadScalesAreInvalidFields) {
  const DdpgAgent agent = trained_agent();
  SnapshotParts alpha_below_one(agent);
  alpha_below_one.action_low[0] = 0.5;
  EXPECT_EQ(rejection_reason(alpha_below_one.encode()), SnapshotErrorReason::kInvalidField);
  SnapshotParts zero_scale(agent);
  zero_scale.state_scale[2] = 0.0;
  EXPECT_EQ(rejection_reason(zero_scale.encode()), SnapshotErrorReason::kInvalidField);
}

// Found by fuzz_policy_snapshot: a tiny positive scale (7.7e-305) passed the old "finite and
// positive" check and made the actor's output inf - inf = NaN; a finite but absurd weight can do
// the same. Both are invalid fields now.
TEST(PolicySnapshot, DegenerateScalesAndAbsurdWeightsAreInvalidFields) {
  const DdpgAgent agent = trained_agent();
  SnapshotParts scales(agent);
  scales.state_scale[0] = 7.7e-305;
  EXPECT_EQ(rejection_reason(scales.encode()), SnapshotErrorReason::kInvalidField);
  scales.state_scale[0] = 1e7;
  EXPECT_EQ(rejection_reason(scales.encode()), SnapshotErrorReason::kInvalidField);
  SnapshotParts weights(agent);
  weights.actor.mutable_parameters()[3] = 1e300;
  EXPECT_EQ(rejection_reason(weights.encode()), SnapshotErrorReason::kInvalidField);
}

}  // namespace
}  // namespace exo::learning
