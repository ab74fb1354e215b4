#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace exo::learning {

struct AdamConfig {
  double learning_rate = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
};

// Adam (Kingma & Ba 2015, Algorithm 1) with bias-corrected moments:
//   m <- b1 m + (1 - b1) g,  v <- b2 v + (1 - b2) g^2,
//   p <- p - lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps).
class AdamOptimizer {
 public:
  AdamOptimizer(Eigen::Index parameter_count, AdamConfig config);

  // One descent step on `parameters` along `gradient` (both parameter_count long).
  void step(Eigen::VectorXd& parameters, const Eigen::VectorXd& gradient);

  const AdamConfig& config() const { return config_; }
  // A schedule's step size from the next step on; throws std::invalid_argument unless finite, > 0.
  void set_learning_rate(double learning_rate);
  const Eigen::VectorXd& first_moment() const { return first_moment_; }
  const Eigen::VectorXd& second_moment() const { return second_moment_; }
  std::int64_t step_count() const { return step_count_; }
  // Restores the moments of a checkpoint; sizes must match.
  void restore(const Eigen::VectorXd& first_moment, const Eigen::VectorXd& second_moment,
               std::int64_t step_count);

 private:
  AdamConfig config_;
  Eigen::VectorXd first_moment_;
  Eigen::VectorXd second_moment_;
  std::int64_t step_count_ = 0;
};

// Scales `gradient` so that its Euclidean norm is at most max_norm (the global norm over every
// parameter of one network, since the gradient is one flat vector). Returns the norm before
// clipping, so the caller can count how often clipping was active.
double clip_by_global_norm(Eigen::VectorXd& gradient, double max_norm);

}  // namespace exo::learning
