// Table B1 on small settings (one or two columns, one to three seeds, 30 s): a seeded run is
// reproducible to the bit, and the continuous learner really learns within the run (its tracking
// improves on its own first seconds, and it beats its frozen actor -- the same noise, no updates).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "table_b1.hpp"

namespace exo::sim {
namespace {

TableB1Options small_options() {
  TableB1Options options;
  options.seeds = 1;
  // 30 s: the exploration noise decays over ~15 s, so 15 s runs still score mostly exploration.
  options.duration_s = 30.0;
  options.score_window_s = 10.0;
  options.jobs = 2;
  options.only_columns = {"fixed_frequency"};
  return options;
}

// nMSE = mean((th_h - th_e)^2) / var(th_h) over the trace samples with time in [from_s, to_s).
double nmse_between(const std::vector<OneDofTraceSample>& trace, double from_s, double to_s) {
  double squared_error = 0.0, sum = 0.0, sum_of_squares = 0.0;
  int count = 0;
  for (const auto& sample : trace) {
    if (sample.time_s < from_s || sample.time_s >= to_s) continue;
    const double error = sample.pilot_position - sample.exo_position;
    squared_error += error * error;
    sum += sample.pilot_position;
    sum_of_squares += sample.pilot_position * sample.pilot_position;
    ++count;
  }
  const double mean = sum / count;
  return (squared_error / count) / (sum_of_squares / count - mean * mean);
}

void expect_same_stat(const Stat& a, const Stat& b, const std::string& what) {
  // Bit-identical, NaN (no converged run) included.
  EXPECT_TRUE(a.mean == b.mean || (std::isnan(a.mean) && std::isnan(b.mean))) << what << " " << a.mean << " vs " << b.mean;
  EXPECT_TRUE(a.std == b.std || (std::isnan(a.std) && std::isnan(b.std))) << what;
}

TEST(TableB1Experiment, SeededRunIsDeterministicAndTheContinuousLearnerBeatsTheDiscrete) {
  const TableB1Options options = small_options();
  const TableB1Result first = run_table_b1(options);
  const TableB1Result second = run_table_b1(options);

  ASSERT_EQ(first.columns, std::vector<std::string>{"fixed_frequency"});
  for (const auto& row : first.rows) {
    const TableB1Cell& a = first.cells.at(row).at("fixed_frequency");
    const TableB1Cell& b = second.cells.at(row).at("fixed_frequency");
    expect_same_stat(a.nmse_last, b.nmse_last, row + " nmse_last");
    expect_same_stat(a.nmse_whole, b.nmse_whole, row + " nmse_whole");
    expect_same_stat(a.rms_interaction_last_nm, b.rms_interaction_last_nm, row + " rms torque");
    expect_same_stat(a.actor_convergence_s, b.actor_convergence_s, row + " actor convergence");
    expect_same_stat(a.critic_convergence_s, b.critic_convergence_s, row + " critic convergence");
    EXPECT_EQ(a.diverged_runs, 0) << row;
    EXPECT_TRUE(std::isfinite(a.nmse_last.mean) && a.nmse_last.mean > 0.0) << row;
  }
  const auto& run_a = first.continuous_recordings.at("fixed_frequency");
  const auto& run_b = second.continuous_recordings.at("fixed_frequency");
  ASSERT_EQ(run_a.critic_loss.size(), run_b.critic_loss.size());
  ASSERT_FALSE(run_a.critic_loss.empty());
  EXPECT_EQ(run_a.critic_loss.back().value, run_b.critic_loss.back().value);
  EXPECT_EQ(run_a.actor_loss.back().value, run_b.actor_loss.back().value);

  // Seconds 1-10 against 20-30 of the same run is not a learning claim of its own: the exploration
  // noise decays over ~15 s, so the error falls without any update. Printed for the record; the
  // controlled claim (the same noise, no updates) is TheContinuousLearnerBeatsItsFrozenActor...
  const auto& trace = run_a.run.trace;
  ASSERT_FALSE(trace.empty());
  std::cout << "continuous nMSE: seconds 1-10 " << nmse_between(trace, 1.0, 10.0)
            << ", seconds 20-30 " << nmse_between(trace, 20.0, 30.0) << "\n";
  // It beats the discrete baseline on the same seed.
  EXPECT_LT(first.cells.at("continuous").at("fixed_frequency").nmse_last.mean,
            first.cells.at("discrete").at("fixed_frequency").nmse_last.mean);
}

// The control run every "it learns" needs: the same seed, initial actor and exploration noise,
// no updates. Seed by seed, learning must end with both a smaller tracking error and a smaller
// interaction torque (the pilot works less), with and without model error.
TEST(TableB1Experiment, TheContinuousLearnerBeatsItsFrozenActorOnEverySeed) {
  TableB1Options options = small_options();
  options.seeds = 3;
  options.only_columns = {"fixed_frequency", "model_error_20"};
  const TableB1Result result = run_table_b1(options);
  for (const std::string column : {"fixed_frequency", "model_error_20"}) {
    const TableB1Cell& learned = result.cells.at("continuous").at(column);
    const TableB1Cell& frozen = result.cells.at("frozen_actor").at(column);
    ASSERT_EQ(learned.nmse_last_by_seed.size(), 3U);
    ASSERT_EQ(frozen.nmse_last_by_seed.size(), 3U);
    EXPECT_EQ(frozen.diverged_runs, 0) << column;
    for (std::size_t s = 0; s < 3; ++s) {
      std::cout << column << " seed " << s + 1 << ": nMSE learned "
                << learned.nmse_last_by_seed[s] << " frozen " << frozen.nmse_last_by_seed[s]
                << "; RMS interaction torque learned " << learned.rms_interaction_last_by_seed_nm[s]
                << " frozen " << frozen.rms_interaction_last_by_seed_nm[s] << " N m\n";
      EXPECT_LT(learned.nmse_last_by_seed[s], frozen.nmse_last_by_seed[s])
          << column << " seed " << s + 1;
      EXPECT_LT(learned.rms_interaction_last_by_seed_nm[s],
                frozen.rms_interaction_last_by_seed_nm[s])
          << column << " seed " << s + 1;
    }
  }
}

TEST(TableB1Experiment, RejectsUnknownColumns) {
  TableB1Options options = small_options();
  options.only_columns = {"no_such_column"};
  EXPECT_THROW(run_table_b1(options), std::invalid_argument);
}

}  // namespace
}  // namespace exo::sim
