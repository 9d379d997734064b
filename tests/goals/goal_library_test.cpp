// The goal kinds of the library beyond the reference's: each against a
// closed form or an independent computation, and its piece gradients
// against central finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_factory.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/frequency_response.hpp"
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
  RejectionGoalConfig rej;
  rej.disturbance = "u";
  rej.outputs = {"y", "u_fb"};
  rej.profile = {{0.1, -20.0}, {2.0, 0.0}};
  goals.push_back(make_goal(rej, arch));
  TrackingGoalConfig track;
  track.axes = {"axis"};
  track.profile = {{0.1, -30.0}, {3.0, -6.0}};
  goals.push_back(make_goal(track, arch));
  MinLoopGainGoalConfig min_gain;
  min_gain.profile = {{0.05, 30.0}, {1.0, 0.0}};
  goals.push_back(make_goal(min_gain, arch));
  MaxLoopGainGoalConfig max_gain;
  max_gain.profile = {{3.0, 0.0}, {30.0, -20.0}};
  goals.push_back(make_goal(max_gain, arch));
  LoopShapeGoalConfig shape;
  shape.profile = {{0.1, 20.0}, {10.0, -20.0}};
  shape.peaks = 2;
  goals.push_back(make_goal(shape, arch));
  std::vector<const Goal*> pointers;
  for (const auto& g : goals) pointers.push_back(g.get());
  testing::expect_gradients_match_fd(arch, context, pointers);
  // Every goal of the list is checked: each has an active piece that moves.
  for (const Goal* g : pointers) {
    context.prepare();
    std::vector<GoalValue> out;
    g->evaluate(context, true, out);
    int moving = 0;
    for (const GoalPiece& piece : out.at(0).pieces) moving += piece.active && piece.gradient.norm() > 0.0;
    EXPECT_GT(moving, 0) << g->kind();
  }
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

TEST(GoalLibrary, RejectionIsThePeakOfTheDisturbanceTransferOverItsBound) {
  Architecture arch = small_loop();
  GoalContext context(arch);
  RejectionGoalConfig c;
  c.disturbance = "u";
  c.outputs = {"y"};
  c.profile = {{1.0, -6.0}};  // flat: |T_uy| <= -6 dB
  const auto goal = make_goal(c, arch);
  const GoalValue v = evaluate_one(*goal, context);
  // An independent dense scan of the closed loop's own realisation.
  const StateSpace cl = arch.closed_loop(0, {"u"}, {"y"});
  const FrequencyResponseEvaluator eval(cl);
  const double lo = kTwoPi * context.options().grid.from_hz, hi = context.grid_rad_s().back();
  double peak = 0.0;
  for (int k = 0; k <= 200000; ++k) {
    const double w = lo * std::pow(hi / lo, k / 200000.0);
    peak = std::max(peak, std::abs(eval.at_rad_s(w)(0, 0)));
  }
  EXPECT_NEAR(v.value / (peak * std::pow(10.0, 6.0 / 20.0)), 1.0, 1e-7);
}

// The loop broken at u of the proportional small loop, in closed form:
// L(z) = k (1 - p)/(z - p), p = exp(-a Ts) (the ZOH of a/(s + a)); the
// feedforward is outside the loop.
std::complex<double> small_loop_gain(const SmallLoopOptions& o, double w) {
  const double p = std::exp(-o.a * testing::kSmallTs);
  return o.k * (1.0 - p) / (std::polar(1.0, w * testing::kSmallTs) - p);
}

// max over [lo, hi] (rad/s) of f, on a dense log-spaced scan and at the
// profile's `kinks` (Hz), where a maximum is a corner the scan would only
// approach to first order.
template <typename F>
double dense_max(F f, double lo, double hi, std::vector<double> kinks = {}) {
  double peak = 0.0;
  for (int k = 0; k <= 200000; ++k) peak = std::max(peak, f(lo * std::pow(hi / lo, k / 200000.0)));
  for (double hz : kinks) {
    if (kTwoPi * hz >= lo && kTwoPi * hz <= hi) peak = std::max(peak, f(kTwoPi * hz));
  }
  return peak;
}

// G(f) of a profile of two points (f0, g0), (f1, g1) on a log-frequency
// line, flat beyond (linear gain).
double two_point_profile(double f0, double g0, double f1, double g1, double f_hz) {
  const double t = std::clamp(std::log(f_hz / f0) / std::log(f1 / f0), 0.0, 1.0);
  return std::pow(10.0, (g0 + t * (g1 - g0)) / 20.0);
}

TEST(GoalLibrary, LoopGainGoalsBoundSAndTOnTheirSideOfTheCrossover) {
  SmallLoopOptions o;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  const double lo = kTwoPi * context.options().grid.from_hz, hi = context.grid_rad_s().back();
  const auto s_of = [&](double w) { return 1.0 / std::abs(1.0 + small_loop_gain(o, w)); };
  const auto t_of = [&](double w) {
    const std::complex<double> l = small_loop_gain(o, w);
    return std::abs(l / (1.0 + l));
  };
  // At least 30 dB at 0.05 Hz falling to 0 dB at 1 Hz: |S| G below 1 Hz.
  MinLoopGainGoalConfig min_gain;
  min_gain.profile = {{0.05, 30.0}, {1.0, 0.0}};
  const double min_expected = dense_max(
      [&](double w) { return s_of(w) * two_point_profile(0.05, 30.0, 1.0, 0.0, w / kTwoPi); }, lo,
      kTwoPi * 1.0, {0.05});
  EXPECT_NEAR(evaluate_one(*make_goal(min_gain, arch), context).value / min_expected, 1.0, 1e-7);
  // At most 0 dB at 3 Hz falling to -20 dB at 30 Hz: |T| / G above 3 Hz.
  MaxLoopGainGoalConfig max_gain;
  max_gain.profile = {{3.0, 0.0}, {30.0, -20.0}};
  const double max_expected = dense_max(
      [&](double w) { return t_of(w) / two_point_profile(3.0, 0.0, 30.0, -20.0, w / kTwoPi); },
      kTwoPi * 3.0, hi, {30.0});
  EXPECT_NEAR(evaluate_one(*make_goal(max_gain, arch), context).value / max_expected, 1.0, 1e-7);
  // The shape 20 dB at 0.1 Hz to -20 dB at 10 Hz crosses 0 dB at 1 Hz: the
  // larger of both sides, each on its side only.
  LoopShapeGoalConfig shape;
  shape.profile = {{0.1, 20.0}, {10.0, -20.0}};
  const auto g_shape = [&](double w) { return two_point_profile(0.1, 20.0, 10.0, -20.0, w / kTwoPi); };
  const double shape_expected =
      std::max(dense_max([&](double w) { return s_of(w) * g_shape(w); }, lo, kTwoPi, {0.1}),
               dense_max([&](double w) { return t_of(w) / g_shape(w); }, kTwoPi, hi, {10.0}));
  const auto shape_goal = make_goal(shape, arch);
  EXPECT_EQ(shape_goal->pieces_per_model(), 6);
  EXPECT_NEAR(evaluate_one(*shape_goal, context).value / shape_expected, 1.0, 1e-7);
  EXPECT_DOUBLE_EQ(first_fall_through_0db_hz(BoundProfile(shape.profile)), 1.0);
  EXPECT_DOUBLE_EQ(last_fall_through_0db_hz(BoundProfile(shape.profile)), 1.0);
  // A minimum gain must start above 0 dB, a maximum end below it.
  min_gain.profile = {{1.0, 0.0}, {2.0, -10.0}};
  EXPECT_THROW(make_goal(min_gain, arch), InputError);
  max_gain.profile = {{1.0, 10.0}, {2.0, 0.0}};
  EXPECT_THROW(make_goal(max_gain, arch), InputError);
}

TEST(GoalLibrary, TrackingIsThePeakOfTheErrorToTheReferenceModel) {
  SmallLoopOptions o;
  o.pi = true;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  TrackingGoalConfig c;
  c.axes = {"axis"};
  c.max_error = 0.2;
  const GoalValue v = evaluate_one(*make_goal(c, arch), context);
  // An independent dense scan of the closed loop's own realisation.
  const StateSpace cl = arch.closed_loop(0, {"cmd"}, {"y", "ref"});
  const FrequencyResponseEvaluator eval(cl);
  const double peak = dense_max(
      [&](double w) {
        const Eigen::MatrixXcd h = eval.at_rad_s(w);
        return std::abs(h(0, 0) - h(1, 0));
      },
      kTwoPi * context.options().grid.from_hz, context.grid_rad_s().back());
  EXPECT_NEAR(v.value / (peak / 0.2), 1.0, 1e-7);
  // The "exact" axis follows its reference model exactly (yy = ref): no error.
  c.axes = {"exact"};
  EXPECT_LT(evaluate_one(*make_goal(c, arch), context).value, 1e-12);
  c.max_error = 0.0;
  EXPECT_THROW(make_goal(c, arch), InputError);
}

// On a closed loop so unstable that its step overflows (pole near -296 per
// step), the time-domain goals and the variance are +inf with zero
// gradients: a point the tuner rejects, not an error that ends the tune.
TEST(GoalLibrary, ADivergingLoopIsInfiniteNotAnError) {
  SmallLoopOptions o;
  o.k = 1e4;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  std::vector<std::unique_ptr<Goal>> goals;
  ActuatorUseGoalConfig use;
  use.axes = {"axis"};
  use.max_total_variation = 2.0;
  goals.push_back(make_goal(use, arch));
  OvershootGoalConfig over;
  over.axes = {"axis"};
  goals.push_back(make_goal(over, arch));
  VarianceGoalConfig var;
  var.inputs = {"cmd"};
  var.outputs = {"y"};
  goals.push_back(make_goal(var, arch));
  for (const auto& g : goals) {
    const GoalValue v = evaluate_one(*g, context, true);
    EXPECT_TRUE(std::isinf(v.value) && v.value > 0.0) << g->kind();
    EXPECT_EQ(v.pieces[0].gradient.norm(), 0.0) << g->kind();
    EXPECT_NE(v.where.find(g->kind() == "variance" ? "unstable" : "diverges"), std::string::npos)
        << v.where;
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
