// A static-output-feedback H-infinity problem tuned to its known optimum.
//
// Plant (continuous, ZOH at Ts): x' = -x + w + u, z = [x; r u], y = x,
// controller u = K y (a 1 x 1 matrix_gain), goal: minimise ||T_wz||_inf.
// The closed loop x' = (K - 1) x + w has
//   |T_wz(jw)|^2 = (1 + r^2 K^2)/(w^2 + (1 - K)^2),
// largest at w = 0, so ||T_wz||_inf = sqrt(1 + r^2 K^2)/(1 - K) for K < 1,
// minimal at K* = -1/r^2 with ||T_wz||_inf* = r/sqrt(1 + r^2). Zero-order
// hold keeps the DC gain and the discrete closed-loop pole e^-Ts + (1 -
// e^-Ts) K* is positive, so the discrete peak is at z = 1 and the discrete
// problem has the same optimum: the closed form is the test's reference.
//
// A Tustin-discretised plant would keep every continuous norm, but gives
// u -> y direct feedthrough, which a static output feedback closes into an
// algebraic loop (rejected by the architecture); the H-infinity norm under
// Tustin is tested against the continuous one in the goal and lti tests.
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/goals/goal_factory.hpp"
#include "aerotune/tune/tune.hpp"
#include "support/diagram_builders.hpp"

namespace aerotune {
namespace {

TEST(HinfStaticOutputFeedback, ReachesTheClosedFormOptimum) {
  const double r = 0.5, ts = 0.01;
  Eigen::MatrixXd a(1, 1), b(1, 2), c(3, 1), d = Eigen::MatrixXd::Zero(3, 2);
  a << -1.0;
  b << 1.0, 1.0;
  c << 1.0, 0.0, 1.0;
  d(1, 1) = r;  // z2 = r u
  Architecture arch =
      testing::static_output_feedback(StateSpace(a, b, c, d), 1, 1, 2, 1, ts, -0.5, -20.0, 0.9);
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

}  // namespace
}  // namespace aerotune
