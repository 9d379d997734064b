// The designed step response used beside an estimate.
#include "aerotune/ident/design_comparison.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "ident/test_systems.hpp"

namespace aerotune {
namespace {

TEST(DesignComparison, ContinuousLoopIsSampledByZoh) {
  // Continuous R-50 roll loop vs its ZOH discretisation stepped by the
  // tests' own simulator.
  const StateSpace c = testing::r50_roll_loop_continuous();
  const DesignedStep d = designed_step_response(c, 0, 0, 0.01, 600);
  const Eigen::VectorXd truth = testing::true_step(testing::r50_roll_loop(0.01), 600);
  EXPECT_LT((d.step - truth).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(d.dc_gain, 1.0, 1e-9);  // integral action
  EXPECT_TRUE(d.note.empty());
  EXPECT_NEAR(d.metrics.final_value, 1.0, 1e-9);
  EXPECT_GT(d.metrics.overshoot_pct, 15.0);  // ~21 % by design
  EXPECT_LT(d.metrics.overshoot_pct, 27.0);
}

TEST(DesignComparison, DiscreteLoopMustShareTheSampleTime) {
  const StateSpace g = testing::second_order(0.01, 5.0, 0.4);
  EXPECT_NO_THROW(designed_step_response(g, 0, 0, 0.01, 100));
  EXPECT_THROW(designed_step_response(g, 0, 0, 0.02, 100), InputError);
  EXPECT_THROW(designed_step_response(g, 1, 0, 0.01, 100), InputError);
  // Too short to settle: the settling time is infinite, not made up.
  const DesignedStep short_record = designed_step_response(g, 0, 0, 0.01, 20);
  EXPECT_TRUE(std::isinf(short_record.metrics.settling_time_s));
}

}  // namespace
}  // namespace aerotune
