// A static-output-feedback H-infinity problem tuned to its known optimum.
//
// Plant (continuous): x' = -x + w + u, z = [x; r u], y = x, controller
// u = K y (a 1 x 1 matrix_gain), goal: minimise ||T_wz||_inf. The closed
// loop x' = (K - 1) x + w has
//   |T_wz(jw)|^2 = (1 + r^2 K^2)/(w^2 + (1 - K)^2),
// largest at w = 0, so ||T_wz||_inf = sqrt(1 + r^2 K^2)/(1 - K) for K < 1,
// minimal at K* = -1/r^2 with ||T_wz||_inf* = r/sqrt(1 + r^2).
//
// Tustin: the bilinear map commutes with closing a static loop, so the
// discrete closed loop is the Tustin image of the continuous one and has
// the same H-infinity norm for every K: the discrete optimum is the
// continuous closed form exactly. The Tustin plant has u -> y direct
// feedthrough, so u = K y is an algebraic loop, solved with the plant.
//
// Zero-order hold keeps the DC gain, and the discrete closed-loop pole
// e^-Ts + (1 - e^-Ts) K* is positive, so the discrete peak is at z = 1 and
// the ZOH problem has the same optimum too.
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/goals/goal_factory.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/tune/tune.hpp"
#include "support/diagram_builders.hpp"

namespace aerotune {
namespace {

constexpr double kR = 0.5, kTs = 0.01;

StateSpace continuous_plant() {
  Eigen::MatrixXd a(1, 1), b(1, 2), c(3, 1), d = Eigen::MatrixXd::Zero(3, 2);
  a << -1.0;
  b << 1.0, 1.0;
  c << 1.0, 0.0, 1.0;
  d(1, 1) = kR;  // z2 = r u
  return StateSpace(a, b, c, d);
}

// Tunes K from -0.5 and checks the optimum against the closed form.
void expect_closed_form_optimum(const StateSpace& plant) {
  const double r = kR;
  Architecture arch = testing::static_output_feedback(plant, 1, 1, 2, 1, kTs, -0.5, -20.0, 0.9);
  GainGoalConfig gain;
  gain.common.name = "hinf";
  gain.common.hard = false;
  gain.inputs = {"w1"};
  gain.outputs = {"z1", "z2"};
  std::vector<std::unique_ptr<Goal>> goals;
  goals.push_back(make_goal(gain, arch));
  goals.push_back(make_goal(StabilityGoalConfig{}, arch));
  TuneOptions options;
  options.starts = 3;
  options.seed = 1;
  options.threads = 1;
  options.soft_tolerance = 0.0;  // polish to the optimum
  options.function_tolerance = 1e-12;
  const TuneResult result = tune(arch, goals, options);
  ASSERT_TRUE(result.summary.feasible) << result.summary.message;
  const double k_star = -1.0 / (r * r), norm_star = r / std::sqrt(1.0 + r * r);
  EXPECT_NEAR(result.summary.soft, norm_star, 1e-7);
  EXPECT_NEAR(result.tunable_values(0), k_star, 2e-3);
}

TEST(HinfStaticOutputFeedback, TustinPlantReachesTheContinuousOptimum) {
  DiscretizationOptions options;
  options.method = DiscretizationMethod::kTustin;
  const StateSpace plant = discretize(continuous_plant(), kTs, options);
  ASSERT_NE(plant.d()(2, 1), 0.0);  // u -> y feedthrough: the loop is algebraic
  expect_closed_form_optimum(plant);
}

TEST(HinfStaticOutputFeedback, ZeroOrderHoldPlantReachesTheClosedFormOptimum) {
  expect_closed_form_optimum(continuous_plant());  // discretised by the plant block (ZOH)
}

}  // namespace
}  // namespace aerotune
