#include "learning/adam.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace exo::learning {

AdamOptimizer::AdamOptimizer(Eigen::Index parameter_count, AdamConfig config)
    : config_(config),
      first_moment_(Eigen::VectorXd::Zero(parameter_count)),
      second_moment_(Eigen::VectorXd::Zero(parameter_count)) {
  if (!(config.learning_rate > 0.0) || !(config.beta1 >= 0.0 && config.beta1 < 1.0) ||
      !(config.beta2 >= 0.0 && config.beta2 < 1.0) || !(config.epsilon > 0.0)) {
    throw std::invalid_argument(
        "AdamOptimizer: need learning_rate > 0, 0 <= beta1, beta2 < 1 and epsilon > 0");
  }
}

void AdamOptimizer::step(Eigen::VectorXd& parameters, const Eigen::VectorXd& gradient) {
  if (parameters.size() != first_moment_.size() || gradient.size() != first_moment_.size()) {
    throw std::invalid_argument("AdamOptimizer::step: expected " + std::to_string(first_moment_.size()) +
                                " parameters and gradients");
  }
  ++step_count_;
  first_moment_ = config_.beta1 * first_moment_ + (1.0 - config_.beta1) * gradient;
  second_moment_ = config_.beta2 * second_moment_ + (1.0 - config_.beta2) * gradient.cwiseAbs2();
  const double t = static_cast<double>(step_count_);
  const double first_correction = 1.0 - std::pow(config_.beta1, t);
  const double second_correction = 1.0 - std::pow(config_.beta2, t);
  parameters.array() -= config_.learning_rate * (first_moment_.array() / first_correction) /
                        ((second_moment_.array() / second_correction).sqrt() + config_.epsilon);
}

void AdamOptimizer::restore(const Eigen::VectorXd& first_moment, const Eigen::VectorXd& second_moment,
                            std::int64_t step_count) {
  if (first_moment.size() != first_moment_.size() || second_moment.size() != second_moment_.size() ||
      step_count < 0) {
    throw std::invalid_argument("AdamOptimizer::restore: moment sizes do not match this optimiser");
  }
  first_moment_ = first_moment;
  second_moment_ = second_moment;
  step_count_ = step_count;
}

void AdamOptimizer::set_learning_rate(double learning_rate) {
  if (!(learning_rate > 0.0) || !std::isfinite(learning_rate)) {
    throw std::invalid_argument("AdamOptimizer: the learning rate must be finite and > 0");
  }
  config_.learning_rate = learning_rate;
}

double clip_by_global_norm(Eigen::VectorXd& gradient, double max_norm) {
  const double norm = gradient.norm();
  if (norm > max_norm && norm > 0.0) {
    gradient *= max_norm / norm;
  }
  return norm;
}

}  // namespace exo::learning
