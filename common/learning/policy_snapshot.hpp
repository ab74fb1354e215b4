#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "learning/action_scaling.hpp"
#include "learning/mlp.hpp"

namespace exo::learning {

// How the weights are stored in a snapshot. Only float64 reproduces the learner's actions
// bit-for-bit; float32 halves the blob and changes actions at the ~1e-7 relative level.
enum class WeightEncoding : std::uint8_t { kFloat32 = 1, kFloat64 = 2 };

// Why a snapshot was rejected.
enum class SnapshotErrorReason {
  kTruncated,           // shorter than the fixed header
  kBadMagic,            // not a policy snapshot at all
  kUnsupportedVersion,  // written by an incompatible format version
  kSizeMismatch,        // blob length or parameter count disagrees with the header / layer sizes
  kChecksumMismatch,    // CRC-32 over the blob does not match: corrupted in transit or storage
  kWrongDimensions,     // the network is not 3 -> 3 or (3 + joint identity) 4 -> 3
  kInvalidField,        // unknown activation/encoding, scale outside [1e-3, 1e6], |weight| > 1e6, bad bounds (e.g. alpha < 1)
  kNonFiniteWeights,    // a NaN or infinite weight
};

const char* to_string(SnapshotErrorReason reason);

class PolicySnapshotError : public std::runtime_error {
 public:
  PolicySnapshotError(SnapshotErrorReason reason, const std::string& detail);
  SnapshotErrorReason reason() const { return reason_; }

 private:
  SnapshotErrorReason reason_;
};

// The exoskeleton joint policy a = (alpha, P, D) = bounds(tanh(actor(x ./ scale))), as loaded
// from a snapshot. Its input x is the joint's state s = (theta, theta_dot, theta_ddot) (3 inputs:
// the rig, or one policy that cannot tell joints apart), or s and the joint's identity feature f
// (4 inputs: HUALEX, learning/presets.hpp's hualex_joint_features(), -1 for a hip and +1 for a
// knee), so that one policy serves both kinds of joint. act() is allocation-free and bit-identical
// to DdpgAgent::act(x, false) of the agent that wrote the snapshot (with WeightEncoding::kFloat64).
class Policy {
 public:
  static constexpr int kJointStateDim = 3;                           // s
  static constexpr int kJointIdentityStateDim = kJointStateDim + 1;  // (s, f)
  static constexpr int kActionDim = 3;
  // Accepted state scales: the input is divided by them before the actor.
  static constexpr double kMinStateScale = 1e-3;
  static constexpr double kMaxStateScale = 1e6;

  // Throws std::invalid_argument if the actor is not 3 -> 3 or 4 -> 3, the scales do not match its
  // inputs, or the scales/bounds are invalid.
  Policy(Mlp actor, const Eigen::VectorXd& state_scale, const Eigen::Vector3d& action_low,
         const Eigen::Vector3d& action_high, std::uint64_t policy_version);

  // 3 (the joint's state) or 4 (its state and its identity feature).
  int state_size() const { return static_cast<int>(actor_.input_size()); }
  bool sees_joint_identity() const { return state_size() == kJointIdentityStateDim; }

  // The gains for a joint in `state` whose identity feature is `joint_feature`: the actor's fourth
  // input when it has four, unused by a 3-input actor (so a caller that serves several joints can
  // always pass it). The feature must be finite.
  Eigen::Vector3d act(const Eigen::Vector3d& state, double joint_feature);
  // A 3-input actor only: throws std::logic_error for a 4-input one (its feature would be missing).
  Eigen::Vector3d act(const Eigen::Vector3d& state);

  const Mlp& actor() const { return actor_; }
  const Eigen::VectorXd& state_scale() const { return state_scale_; }
  const Eigen::VectorXd& action_low() const { return scaling_.low(); }
  const Eigen::VectorXd& action_high() const { return scaling_.high(); }
  std::uint64_t policy_version() const { return policy_version_; }

 private:
  Mlp actor_;
  MlpWorkspace workspace_;
  Eigen::VectorXd state_scale_;
  ActionScaling scaling_;
  std::uint64_t policy_version_;
  Eigen::VectorXd input_;  // (s) or (s, f), preallocated
  Eigen::VectorXd unit_action_;
  Eigen::VectorXd action_;
};

// Binary layout (all integers and floats little-endian):
//   offset  size  field
//   0       4     magic "EXPS"
//   4       2     u16 format version (kFormatVersion)
//   6       1     u8 hidden activation (Activation: 1 tanh, 2 relu)
//   7       1     u8 weight encoding (WeightEncoding: 1 float32, 2 float64)
//   8       4     u32 total blob size in bytes, including the checksum
//   12      8     u64 policy version (the learner's update count when the snapshot was taken)
//   20      4     u32 layer count n (input, hidden..., output)
//   24      4n    u32 layer sizes
//   ...     8*in  f64 state scales (state is divided by these before the network)
//   ...     8*out f64 action lower bounds, then 8*out f64 action upper bounds
//   ...     4     u32 parameter count (must equal the count implied by the layer sizes)
//   ...     4 or 8 per parameter: weights in Mlp::parameters() order (per layer W column-major, b)
//   end-4   4     u32 CRC-32 (byte_codec.hpp) of every preceding byte
class PolicySnapshot {
 public:
  static constexpr std::array<std::uint8_t, 4> kMagic{{'E', 'X', 'P', 'S'}};
  static constexpr std::uint16_t kFormatVersion = 1;
  // Upper bound on any layer width, so a corrupt header cannot request gigabytes.
  static constexpr std::uint32_t kMaxLayerSize = 4096;
  // Largest accepted |weight|: a trained actor's weights are O(1); 1e6 is absurd already.
  static constexpr double kMaxWeight = 1e6;

  // Any dimensions may be encoded (decode() enforces the exoskeleton's 3 -> 3 or 4 -> 3). The
  // layout records the layer sizes and one state scale per input, so a 4-input actor needs no
  // other format version; a decoder older than 4-input actors rejects them as kWrongDimensions.
  static std::vector<std::uint8_t> encode(const Mlp& actor, const Eigen::VectorXd& state_scale,
                                          const Eigen::VectorXd& action_low, const Eigen::VectorXd& action_high,
                                          std::uint64_t policy_version,
                                          WeightEncoding encoding = WeightEncoding::kFloat64);

  // Throws PolicySnapshotError with a reason() and a message naming the offending field.
  static Policy decode(const std::vector<std::uint8_t>& bytes);
  static Policy decode(const std::uint8_t* data, std::size_t size);
};

}  // namespace exo::learning
