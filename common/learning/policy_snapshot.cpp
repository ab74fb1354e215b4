#include "learning/policy_snapshot.hpp"

#include <cmath>
#include <cstring>

#include "learning/byte_codec.hpp"

namespace exo::learning {
namespace {

// magic, version, activation, encoding, total size, policy version, layer count.
constexpr std::size_t kFixedHeaderBytes = 4 + 2 + 1 + 1 + 4 + 8 + 4;
constexpr std::size_t kChecksumBytes = 4;

[[noreturn]] void reject(SnapshotErrorReason reason, const std::string& detail) {
  throw PolicySnapshotError(reason, detail);
}

}  // namespace

const char* to_string(SnapshotErrorReason reason) {
  switch (reason) {
    case SnapshotErrorReason::kTruncated:
      return "truncated";
    case SnapshotErrorReason::kBadMagic:
      return "bad magic";
    case SnapshotErrorReason::kUnsupportedVersion:
      return "unsupported version";
    case SnapshotErrorReason::kSizeMismatch:
      return "size mismatch";
    case SnapshotErrorReason::kChecksumMismatch:
      return "checksum mismatch";
    case SnapshotErrorReason::kWrongDimensions:
      return "wrong dimensions";
    case SnapshotErrorReason::kInvalidField:
      return "invalid field";
    case SnapshotErrorReason::kNonFiniteWeights:
      return "non-finite weights";
  }
  return "unknown";
}

PolicySnapshotError::PolicySnapshotError(SnapshotErrorReason reason, const std::string& detail)
    : std::runtime_error(std::string("policy snapshot rejected (") + to_string(reason) + "): " + detail),
      reason_(reason) {}

Policy::Policy(Mlp actor, const Eigen::VectorXd& state_scale, const Eigen::Vector3d& action_low,
               const Eigen::Vector3d& action_high, std::uint64_t policy_version)
    : actor_(std::move(actor)),
      workspace_(actor_, 1),
      state_scale_(state_scale),
      scaling_(action_low, action_high),
      policy_version_(policy_version),
      input_(Eigen::VectorXd::Zero(actor_.input_size())),
      unit_action_(Eigen::VectorXd::Zero(kActionDim)),
      action_(Eigen::VectorXd::Zero(kActionDim)) {
  const Eigen::Index inputs = actor_.input_size();
  if ((inputs != kJointStateDim && inputs != kJointIdentityStateDim) || actor_.output_size() != kActionDim) {
    throw std::invalid_argument("Policy: the actor must map 3 states (4 with the joint's identity) to 3 actions, got " +
                                std::to_string(inputs) + " -> " + std::to_string(actor_.output_size()));
  }
  if (state_scale_.size() != inputs) {
    throw std::invalid_argument("Policy: " + std::to_string(state_scale_.size()) + " state scales for an actor with " +
                                std::to_string(inputs) + " inputs");
  }
  for (Eigen::Index i = 0; i < inputs; ++i) {
    // A scale near 0 divides the state into ~1e300 and the actor's output into inf - inf = NaN
    // (found by fuzz_policy_snapshot): the joint states are rad, rad/s, rad/s^2 of order 1-100,
    // the joint feature +-1.
    if (!(state_scale_[i] >= kMinStateScale && state_scale_[i] <= kMaxStateScale)) {
      throw std::invalid_argument("Policy: state scale " + std::to_string(i) + " is " +
                                  std::to_string(state_scale_[i]) + ", not in [1e-3, 1e6]");
    }
  }
  // Action 0 is the sensitivity factor alpha; SAC needs alpha >= 1 (alpha < 1 would make the
  // exoskeleton oppose the pilot: tau_e = (1 - 1/alpha) * model torque changes sign).
  if (!(action_low[0] >= 1.0)) {
    throw std::invalid_argument("Policy: the lower bound of alpha must be >= 1, got " + std::to_string(action_low[0]));
  }
}

Eigen::Vector3d Policy::act(const Eigen::Vector3d& state, double joint_feature) {
  input_.head<kJointStateDim>() = state;
  if (input_.size() == kJointIdentityStateDim) input_[kJointStateDim] = joint_feature;
  evaluate_deterministic_policy(actor_, workspace_, state_scale_, scaling_, input_, unit_action_, action_);
  return action_;
}

Eigen::Vector3d Policy::act(const Eigen::Vector3d& state) {
  if (sees_joint_identity()) {
    throw std::logic_error("Policy::act: this actor also takes the joint's identity; pass its feature");
  }
  return act(state, 0.0);
}

std::vector<std::uint8_t> PolicySnapshot::encode(const Mlp& actor, const Eigen::VectorXd& state_scale,
                                                 const Eigen::VectorXd& action_low,
                                                 const Eigen::VectorXd& action_high, std::uint64_t policy_version,
                                                 WeightEncoding encoding) {
  if (state_scale.size() != actor.input_size() || action_low.size() != actor.output_size() ||
      action_high.size() != actor.output_size()) {
    throw std::invalid_argument("PolicySnapshot::encode: scales and bounds must match the actor's dimensions");
  }
  if (encoding != WeightEncoding::kFloat32 && encoding != WeightEncoding::kFloat64) {
    throw std::invalid_argument("PolicySnapshot::encode: unknown weight encoding");
  }
  const std::vector<int>& sizes = actor.layer_sizes();
  const std::size_t weight_bytes = encoding == WeightEncoding::kFloat64 ? 8 : 4;
  const std::size_t total = kFixedHeaderBytes + 4 * sizes.size() + 8 * static_cast<std::size_t>(state_scale.size()) +
                            16 * static_cast<std::size_t>(action_low.size()) + 4 +
                            weight_bytes * static_cast<std::size_t>(actor.parameter_count()) + kChecksumBytes;

  ByteWriter writer;
  writer.raw(kMagic.data(), kMagic.size());
  writer.u16(kFormatVersion);
  writer.u8(static_cast<std::uint8_t>(actor.hidden_activation()));
  writer.u8(static_cast<std::uint8_t>(encoding));
  writer.u32(static_cast<std::uint32_t>(total));
  writer.u64(policy_version);
  writer.u32(static_cast<std::uint32_t>(sizes.size()));
  for (int size : sizes) writer.u32(static_cast<std::uint32_t>(size));
  for (Eigen::Index i = 0; i < state_scale.size(); ++i) writer.f64(state_scale[i]);
  for (Eigen::Index i = 0; i < action_low.size(); ++i) writer.f64(action_low[i]);
  for (Eigen::Index i = 0; i < action_high.size(); ++i) writer.f64(action_high[i]);
  writer.u32(static_cast<std::uint32_t>(actor.parameter_count()));
  const Eigen::VectorXd& parameters = actor.parameters();
  for (Eigen::Index i = 0; i < parameters.size(); ++i) {
    if (encoding == WeightEncoding::kFloat64) {
      writer.f64(parameters[i]);
    } else {
      writer.f32(static_cast<float>(parameters[i]));
    }
  }
  writer.u32(crc32(writer.bytes().data(), writer.size()));
  return writer.take();
}

Policy PolicySnapshot::decode(const std::vector<std::uint8_t>& bytes) { return decode(bytes.data(), bytes.size()); }

Policy PolicySnapshot::decode(const std::uint8_t* data, std::size_t size) {
  if (size < kFixedHeaderBytes + kChecksumBytes) {
    reject(SnapshotErrorReason::kTruncated, "the blob has " + std::to_string(size) + " bytes, the header alone needs " +
                                                std::to_string(kFixedHeaderBytes + kChecksumBytes));
  }
  if (std::memcmp(data, kMagic.data(), kMagic.size()) != 0) {
    reject(SnapshotErrorReason::kBadMagic, "the blob does not start with \"EXPS\"; it is not a policy snapshot");
  }
  ByteReader reader(data + kMagic.size(), size - kMagic.size(), "policy snapshot");
  const std::uint16_t version = reader.u16();
  if (version != kFormatVersion) {
    reject(SnapshotErrorReason::kUnsupportedVersion, "format version " + std::to_string(version) +
                                                         ", this build reads version " + std::to_string(kFormatVersion));
  }
  const std::uint8_t activation_code = reader.u8();
  const std::uint8_t encoding_code = reader.u8();
  const std::uint32_t declared_size = reader.u32();
  if (declared_size != size) {
    reject(SnapshotErrorReason::kSizeMismatch, "the header declares " + std::to_string(declared_size) +
                                                   " bytes but the blob has " + std::to_string(size) +
                                                   " (truncated or padded in transit?)");
  }
  std::uint32_t stored_crc = 0;
  for (int i = 0; i < 4; ++i) {
    stored_crc |= static_cast<std::uint32_t>(data[size - kChecksumBytes + static_cast<std::size_t>(i)]) << (8 * i);
  }
  const std::uint32_t computed_crc = crc32(data, size - kChecksumBytes);
  if (stored_crc != computed_crc) {
    reject(SnapshotErrorReason::kChecksumMismatch, "CRC-32 is " + std::to_string(computed_crc) + ", the blob says " +
                                                       std::to_string(stored_crc) + "; the blob is corrupted");
  }

  // From here on the bytes are what the writer produced; remaining errors are inconsistent or
  // unacceptable content.
  if (activation_code != static_cast<std::uint8_t>(Activation::kTanh) &&
      activation_code != static_cast<std::uint8_t>(Activation::kRelu)) {
    reject(SnapshotErrorReason::kInvalidField, "unknown hidden activation code " + std::to_string(activation_code));
  }
  if (encoding_code != static_cast<std::uint8_t>(WeightEncoding::kFloat32) &&
      encoding_code != static_cast<std::uint8_t>(WeightEncoding::kFloat64)) {
    reject(SnapshotErrorReason::kInvalidField, "unknown weight encoding code " + std::to_string(encoding_code));
  }
  const std::uint64_t policy_version = reader.u64();
  const std::uint32_t layer_count = reader.u32();
  if (layer_count < 2 || layer_count > 64) {
    reject(SnapshotErrorReason::kSizeMismatch, "layer count " + std::to_string(layer_count) + " is not in [2, 64]");
  }
  try {
    std::vector<int> layer_sizes;
    for (std::uint32_t i = 0; i < layer_count; ++i) {
      const std::uint32_t layer_size = reader.u32();
      if (layer_size == 0 || layer_size > kMaxLayerSize) {
        reject(SnapshotErrorReason::kSizeMismatch, "layer " + std::to_string(i) + " has size " +
                                                       std::to_string(layer_size) + ", allowed is 1.." +
                                                       std::to_string(kMaxLayerSize));
      }
      layer_sizes.push_back(static_cast<int>(layer_size));
    }
    const int inputs = layer_sizes.front(), outputs = layer_sizes.back();
    if ((inputs != Policy::kJointStateDim && inputs != Policy::kJointIdentityStateDim) ||
        outputs != Policy::kActionDim) {
      reject(SnapshotErrorReason::kWrongDimensions,
             "the network maps " + std::to_string(inputs) + " inputs to " + std::to_string(outputs) +
                 " outputs; a joint policy maps 3 inputs (theta, theta_dot, theta_ddot) or 4 (the same "
                 "and the joint's identity) to 3 outputs (alpha, P, D)");
    }
    Eigen::VectorXd state_scale(inputs);
    Eigen::Vector3d action_low;
    Eigen::Vector3d action_high;
    for (int i = 0; i < inputs; ++i) state_scale[i] = reader.f64();
    for (int i = 0; i < 3; ++i) action_low[i] = reader.f64();
    for (int i = 0; i < 3; ++i) action_high[i] = reader.f64();
    Mlp actor(layer_sizes, static_cast<Activation>(activation_code));
    const std::uint32_t parameter_count = reader.u32();
    if (static_cast<Eigen::Index>(parameter_count) != actor.parameter_count()) {
      reject(SnapshotErrorReason::kSizeMismatch, "the blob stores " + std::to_string(parameter_count) +
                                                     " weights, the layer sizes need " +
                                                     std::to_string(actor.parameter_count()));
    }
    const std::size_t weight_bytes = encoding_code == static_cast<std::uint8_t>(WeightEncoding::kFloat64) ? 8 : 4;
    if (reader.remaining() != weight_bytes * parameter_count + kChecksumBytes) {
      reject(SnapshotErrorReason::kSizeMismatch, "the weights occupy " + std::to_string(reader.remaining() - kChecksumBytes) +
                                                     " bytes, " + std::to_string(weight_bytes * parameter_count) +
                                                     " were expected");
    }
    Eigen::VectorXd parameters(actor.parameter_count());
    for (Eigen::Index i = 0; i < parameters.size(); ++i) {
      parameters[i] = weight_bytes == 8 ? reader.f64() : static_cast<double>(reader.f32());
      if (!std::isfinite(parameters[i])) {
        reject(SnapshotErrorReason::kNonFiniteWeights, "weight " + std::to_string(i) + " is " + std::to_string(parameters[i]));
      }
      if (std::abs(parameters[i]) > kMaxWeight) {
        reject(SnapshotErrorReason::kInvalidField,
               "weight " + std::to_string(i) + " is " + std::to_string(parameters[i]) + ", beyond +-1e6");
      }
    }
    actor.set_parameters(parameters);
    try {
      return Policy(std::move(actor), state_scale, action_low, action_high, policy_version);
    } catch (const std::invalid_argument& error) {
      reject(SnapshotErrorReason::kInvalidField, error.what());
    }
  } catch (const TruncatedInputError& error) {
    reject(SnapshotErrorReason::kSizeMismatch, error.what());
  }
}

}  // namespace exo::learning
