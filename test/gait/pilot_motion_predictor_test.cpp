// The PD's prediction of the pilot's joints: the terrain's DMPs at the classifier's progress plus
// the lead, and no prediction (never an exception on the 1 kHz path) without a usable progress.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gait/gait_data.hpp"
#include "gait/pilot_motion_predictor.hpp"

using namespace exo::gait;

namespace {

GaitPatternGenerator patterns() {
  static const NormativeGaitData data =
      load_normative_gait(std::string(EXO_SOURCE_DIR) + "/deploy/data/normative_gait.csv");
  return GaitPatternGenerator(data);
}

}  // namespace

TEST(PilotMotionPredictor, EvaluatesTheTerrainsDmpAheadByTheLead) {
  const auto generator = patterns();
  for (Terrain terrain : {Terrain::kFlat, Terrain::kSlope, Terrain::kStairs}) {
    PilotMotionPredictor predictor(generator, {terrain, 0.02});
    LegJointPrediction p;
    ASSERT_TRUE(predictor.predict(0.99, true, 1.0, p));
    // 0.99 + 0.02 s x 1 Hz wraps to 0.01.
    const auto expected = generator.predict(walking_environment(terrain), 0.01, 1.0);
    EXPECT_NEAR(p.hip_rad, expected.hip.y, 1e-12) << to_string(terrain);
    EXPECT_NEAR(p.knee_rate_rad_s, expected.knee.yd, 1e-9) << to_string(terrain);
  }
}

TEST(PilotMotionPredictor, NoPredictionWithoutAUsableProgress) {
  PilotMotionPredictor predictor(patterns(), {});
  LegJointPrediction p{1.0, 2.0, 3.0, 4.0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(predictor.predict(0.3, false, 1.0, p));  // no stride period yet
  EXPECT_FALSE(predictor.predict(nan, true, 1.0, p));   // corrupt message
  EXPECT_FALSE(predictor.predict(0.3, true, 0.0, p));
  EXPECT_FALSE(predictor.predict(0.3, true, std::numeric_limits<double>::infinity(), p));
  EXPECT_EQ(p.hip_rad, 1.0);  // untouched
  EXPECT_THROW(PilotMotionPredictor(patterns(), {Terrain::kFlat, -0.01}), std::invalid_argument);
}
