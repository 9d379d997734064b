// The goal kinds of the library beyond the reference's: each against a
// closed form or an independent computation, and its piece gradients
// against central finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_factory.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/interconnect.hpp"
#include "aerotune/lti/simulate.hpp"
#include "aerotune/lti/transfer_function.hpp"
#include "goals/goal_test_helpers.hpp"
#include "support/diagram_builders.hpp"

namespace aerotune {
namespace {

using testing::small_loop;
using testing::SmallLoopOptions;

GoalValue evaluate_one(const Goal& goal, GoalContext& context, bool gradient = false) {
  context.prepare();
  std::vector<GoalValue> out;
  goal.evaluate(context, gradient, out);
  return out.at(0);
}

// The closed loop's step response from `input` to `output`, simulated
// independently of the goal context.
Eigen::VectorXd step_of(const Architecture& arch, const std::string& input, const std::string& output,
                        int steps) {
  const StateSpace cl = arch.closed_loop(0, {input}, {output});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(cl.num_states()), y(steps + 1);
  for (int k = 0; k <= steps; ++k) {
    y(k) = (cl.c() * x + cl.d().col(0))(0);
    x = cl.a() * x + cl.b().col(0);
  }
  return y;
}

TEST(GoalLibrary, EveryNewKindsGradientsMatchFiniteDifferences) {
  SmallLoopOptions o;
  o.pi = true;
  o.k = 2.0;
  o.ki = 15.0;
  o.ff_on_ref = true;
  o.zeta = 0.8;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  std::vector<std::unique_ptr<Goal>> goals;
  GainGoalConfig gain;
  gain.inputs = {"cmd"};
  gain.outputs = {"y", "u"};
  gain.output_weight = WeightFunction{{1.0, 2.0}, {1.0, 20.0}};
  gain.input_weight = WeightFunction{{3.0}, {1.0, 3.0}};
  gain.peaks = 2;
  goals.push_back(make_goal(gain, arch));
  ActuatorUseGoalConfig use;
  use.axes = {"axis"};
  use.step_size = 0.5;
  use.max_total_variation = 2.0;
  goals.push_back(make_goal(use, arch));
  OvershootGoalConfig over;
  over.axes = {"axis"};
  goals.push_back(make_goal(over, arch));
  VarianceGoalConfig var;
  var.inputs = {"cmd", "u"};
  var.outputs = {"y", "u_fb"};
  goals.push_back(make_goal(var, arch));
  std::vector<const Goal*> pointers;
  for (const auto& g : goals) pointers.push_back(g.get());
  testing::expect_gradients_match_fd(arch, context, pointers);
  ControllerPolesGoalConfig cp;
  cp.blocks = {"ff"};
  cp.min_damping = 0.5;
  cp.max_frequency_rad_s = 200.0;
  const auto poles = make_goal(cp, arch);
  testing::expect_gradients_match_fd(arch, context, {poles.get()}, 1e-5, 1e-5, 1e-3, true);
}

TEST(GoalLibrary, ActuatorUseIsThePeakOverTheLimitAndTheTravel) {
  Architecture arch = small_loop();
  GoalContext context(arch);
  ActuatorUseGoalConfig c;
  c.axes = {"axis"};
  c.step_size = 0.4;
  c.fraction = 0.5;
  c.actuator_lower = -2.0;
  c.actuator_upper = 2.0;
  c.horizon_s = 1.0;
  c.max_total_variation = 3.0;
  const auto goal = make_goal(c, arch);
  const GoalValue v = evaluate_one(*goal, context);
  const Eigen::VectorXd u = step_of(arch, "cmd", "u", 100);
  double tv = 0.0;
  for (int k = 0; k < 100; ++k) tv += std::abs(u(k + 1) - u(k));
  EXPECT_NEAR(v.pieces[0].value, u.cwiseAbs().maxCoeff() * 0.4 / (0.5 * 2.0), 1e-12);
  EXPECT_NEAR(v.pieces[3].value, tv * 0.4 / 3.0, 1e-12);
}

TEST(GoalLibrary, OvershootIsThePercentAboveTheSteadyState) {
  SmallLoopOptions o;
  o.pi = true;
  o.k = 0.5;
  o.ki = 100.0;  // wn^2 = a kI, 2 zeta wn = a (1 + kP): zeta 0.13
  o.wn_hz = 20.0;  // a command filter well above the loop
  o.zeta = 0.9;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  OvershootGoalConfig c;
  c.axes = {"axis"};
  c.max_percent = 5.0;
  const auto goal = make_goal(c, arch);
  const GoalValue v = evaluate_one(*goal, context);
  const Eigen::VectorXd y = step_of(arch, "cmd", "y", 300);
  const StateSpace cl = arch.closed_loop(0, {"cmd"}, {"y"});
  const double y_inf = (cl.c() * (Eigen::MatrixXd::Identity(cl.num_states(), cl.num_states()) - cl.a())
                                      .partialPivLu().solve(cl.b()) + cl.d())(0, 0);
  const double overshoot = 100.0 * (y.maxCoeff() / y_inf - 1.0);
  ASSERT_GT(overshoot, 1.0);
  EXPECT_NEAR(v.value, overshoot / 5.0, 1e-9);
}

TEST(GoalLibrary, VarianceIsTheSumOfSquaredImpulseResponses) {
  Architecture arch = small_loop();
  GoalContext context(arch);
  VarianceGoalConfig c;
  c.inputs = {"cmd"};
  c.outputs = {"y", "u"};
  c.input_variance = 0.25;
  c.max_variance = 2.0;
  const auto goal = make_goal(c, arch);
  const GoalValue v = evaluate_one(*goal, context);
  // sum_k ||h_k||^2 by simulating the impulse response to decay.
  const StateSpace cl = arch.closed_loop(0, {"cmd"}, {"y", "u"});
  double sum = cl.d().squaredNorm();
  Eigen::VectorXd x = cl.b().col(0);
  for (int k = 0; k < 20000; ++k) {
    sum += (cl.c() * x).squaredNorm();
    x = cl.a() * x;
  }
  EXPECT_NEAR(v.value, 0.25 * sum / 2.0, 1e-12 * sum);
}

TEST(GoalLibrary, ControllerPolesMeasureTheBlocksOwnPoles) {
  Architecture arch = small_loop();  // ff = c (z - a)/(z - b), b = 0.3
  GoalContext context(arch);
  ControllerPolesGoalConfig c;
  c.min_decay = 50.0;
  c.decay_scale = 10.0;
  c.max_frequency_rad_s = 100.0;
  const auto goal = make_goal(c, arch);  // the default blocks: those with a tunable A (ff)
  const GoalValue v = evaluate_one(*goal, context);
  const double s = std::log(0.3) / testing::kSmallTs;  // -120.4 1/s
  EXPECT_NEAR(v.pieces[0].value, 1.0 + (s + 50.0) / 10.0, 1e-12);
  EXPECT_NEAR(v.pieces[c.poles].value, -s / 100.0, 1e-12);
  EXPECT_NEAR(v.value, -s / 100.0, 1e-12);
  ControllerPolesGoalConfig bad;
  bad.blocks = {"fff"};
  try {
    make_goal(bad, arch);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'ff'"), std::string::npos) << e.what();
  }
}

// w -> z a resonance so sharp (zeta = 0.0005 at 7.3 Hz) that the 400-point
// grid misses it: the goal reports the exact norm 1/(2 zeta sqrt(1 - zeta^2))
// (Tustin keeps the continuous peak), not the grid's maximum.
TEST(GoalLibrary, GainReportsTheExactNormWhereTheGridMissesThePeak) {
  const double ts = 0.004, zeta = 0.0005, w0 = kTwoPi * 7.3;
  DiscretizationOptions tustin;
  tustin.method = DiscretizationMethod::kTustin;
  const StateSpace resonance =
      discretize(transfer_function({w0 * w0}, {1.0, 2.0 * zeta * w0, w0 * w0}), ts, tustin);
  const StateSpace lag = discretize(transfer_function({5.0}, {1.0, 5.0}), ts);  // u -> y, no feedthrough
  Architecture arch = testing::static_output_feedback(append(resonance, lag), 1, 1, 1, 1, ts, 0.1);
  GoalContextOptions options;
  options.grid.points = 400;
  GoalContext context(arch, options);
  GainGoalConfig c;
  c.inputs = {"w1"};
  c.outputs = {"z1"};
  const auto goal = make_goal(c, arch);
  const GoalValue v = evaluate_one(*goal, context);
  const double exact = 1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta));
  EXPECT_NEAR(v.value / exact, 1.0, 1e-8);
  // At the continuous peak's frequency warped by Tustin: tan(w Ts/2) = w_c Ts/2.
  const double peak_hz = 2.0 / ts * std::atan(w0 * std::sqrt(1.0 - 2.0 * zeta * zeta) * ts / 2.0) / kTwoPi;
  EXPECT_NEAR(v.frequency_hz / peak_hz, 1.0, 1e-6);
  // The grid maximum, for contrast.
  double grid_max = 0.0;
  for (int k = 0; k < 400; ++k) grid_max = std::max(grid_max, std::abs(context.grid_value(context.frequency_channel("w1", "z1"), 0, k)));
  EXPECT_LT(grid_max, 0.5 * exact);
}

}  // namespace
}  // namespace aerotune
