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

DdpgAgent trained_agent() {
  DdpgConfig config;
  config.seed = 21;
  DdpgAgent agent(config);
  DeterministicRng environment(2);
  for (int step = 0; step < 200; ++step) {
    const Eigen::Vector3d state(environment.uniform(-0.5, 0.5), environment.uniform(-3, 3), environment.uniform(-20, 20));
    const Eigen::VectorXd action = agent.act(state, true);
    agent.observe(state, action, -std::abs(state[0]) - 0.01 * action[1], state * 0.9);
    agent.train(1);
  }
  return agent;
}

// Re-seals a modified blob with a valid CRC, so the test reaches the checks behind the checksum.
void reseal(std::vector<std::uint8_t>& blob) {
  const std::uint32_t crc = crc32(blob.data(), blob.size() - 4);
  for (int i = 0; i < 4; ++i) blob[blob.size() - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
}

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

TEST(PolicySnapshot, WrongDimensionsAreRejected) {
  DdpgConfig config;
  config.state_dim = 2;
  config.state_scale = Eigen::Vector2d(0.5, 3.0);
  DdpgAgent two_state_agent(config);
  EXPECT_EQ(rejection_reason(two_state_agent.snapshot()), SnapshotErrorReason::kWrongDimensions);

  DdpgConfig four_actions;
  four_actions.action_dim = 4;
  four_actions.action_low = Eigen::Vector4d(1, 0, 0, 0);
  four_actions.action_high = Eigen::Vector4d(10, 100, 10, 1);
  EXPECT_EQ(rejection_reason(DdpgAgent(four_actions).snapshot()), SnapshotErrorReason::kWrongDimensions);
}

TEST(PolicySnapshot, InconsistentLayerSizesAreASizeMismatch) {
  std::vector<std::uint8_t> blob = trained_agent().snapshot();
  // First hidden layer 32 -> 31: the stored parameter count no longer fits the layer sizes.
  blob[kLayerSizesOffset + 4] = 31;
  reseal(blob);
  EXPECT_EQ(rejection_reason(blob), SnapshotErrorReason::kSizeMismatch);
}

TEST(PolicySnapshot, NonFiniteWeightsAreRejected) {
  DdpgAgent agent = trained_agent();
  Mlp actor = agent.actor();
  actor.mutable_parameters()[5] = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::uint8_t> blob = PolicySnapshot::encode(actor, agent.config().state_scale, agent.config().action_low,
                                                                agent.config().action_high, 1);
  EXPECT_EQ(rejection_reason(blob), SnapshotErrorReason::kNonFiniteWeights);
}

TEST(PolicySnapshot, AlphaBelowOneAndBadScalesAreInvalidFields) {
  DdpgAgent agent = trained_agent();
  Eigen::VectorXd low = agent.config().action_low;
  low[0] = 0.5;
  EXPECT_EQ(rejection_reason(PolicySnapshot::encode(agent.actor(), agent.config().state_scale, low,
                                                    agent.config().action_high, 1)),
            SnapshotErrorReason::kInvalidField);
  Eigen::VectorXd scale = agent.config().state_scale;
  scale[2] = 0.0;
  EXPECT_EQ(rejection_reason(PolicySnapshot::encode(agent.actor(), scale, agent.config().action_low,
                                                    agent.config().action_high, 1)),
            SnapshotErrorReason::kInvalidField);
}

// Found by fuzz_policy_snapshot: a tiny positive scale (7.7e-305) passed the old "finite and
// positive" check and made the actor's output inf - inf = NaN; a finite but absurd weight can do
// the same. Both are invalid fields now.
TEST(PolicySnapshot, DegenerateScalesAndAbsurdWeightsAreInvalidFields) {
  DdpgAgent agent = trained_agent();
  Eigen::VectorXd scale = agent.config().state_scale;
  scale[0] = 7.7e-305;
  EXPECT_EQ(rejection_reason(PolicySnapshot::encode(agent.actor(), scale, agent.config().action_low,
                                                    agent.config().action_high, 1)),
            SnapshotErrorReason::kInvalidField);
  scale[0] = 1e7;
  EXPECT_EQ(rejection_reason(PolicySnapshot::encode(agent.actor(), scale, agent.config().action_low,
                                                    agent.config().action_high, 1)),
            SnapshotErrorReason::kInvalidField);
  Mlp actor = agent.actor();
  actor.mutable_parameters()[3] = 1e300;
  EXPECT_EQ(rejection_reason(PolicySnapshot::encode(actor, agent.config().state_scale, agent.config().action_low,
                                                    agent.config().action_high, 1)),
            SnapshotErrorReason::kInvalidField);
}

}  // namespace
}  // namespace exo::learning
