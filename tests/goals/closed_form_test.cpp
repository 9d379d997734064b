// Goal values of a small loop against closed forms: the ZOH first-order
// plant Gd(z) = (1 - p)/(z - p), p = exp(-a Ts), under a gain k gives
//   S = (z - p)/(z - q),  q = p - k (1 - p) (the closed-loop pole),
//   S - 1/2 = (z - q1) / (2 (z - q)),  q1 = p + k (1 - p),
// whose magnitudes on the unit circle are monotone in cos(w Ts), so their
// maxima over the grid sit at its ends. The critically damped command
// filter's ZOH samples are the continuous step response
//   ref(t) = 1 - (1 + w t) e^{-w t},  rate(t) = w^2 t e^{-w t},  w = 2 pi wn.
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/goals/goal_factory.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/lti/margins.hpp"
#include "goals/goal_test_helpers.hpp"

namespace aerotune {
namespace {

using cd = std::complex<double>;
using testing::kSmallTs;
using testing::small_loop;
using testing::SmallLoopOptions;

// |z - x|^2 on the unit circle at w.
double dist2(double w, double x) {
  const double c = std::cos(w * kSmallTs);
  return 1.0 - 2.0 * x * c + x * x;
}

std::vector<GoalValue> evaluate(const Goal& goal, GoalContext& context, bool gradient = false) {
  std::vector<GoalValue> out;
  context.prepare();
  goal.evaluate(context, gradient, out);
  return out;
}

TEST(ClosedForm, DiskMarginOfFirstOrderLoop) {
  SmallLoopOptions o;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  const auto goal = make_goal(MarginsGoalConfig{}, arch);
  const auto out = evaluate(*goal, context);
  ASSERT_EQ(out.size(), 1u);
  const double p = std::exp(-o.a * kSmallTs);
  const double q = p - o.k * (1 - p), q1 = p + o.k * (1 - p);
  const auto& grid = context.grid_rad_s();
  double best = 0.0;
  for (double w : {grid.front(), grid.back()}) {
    best = std::max(best, 0.5 * std::sqrt(dist2(w, q1) / dist2(w, q)));
  }
  const double alpha = required_disk_alpha(6.0, 45.0);
  EXPECT_NEAR(alpha, 0.8284271247461903, 1e-12);
  EXPECT_NEAR(out[0].value, alpha * best, 1e-12);
  // Monotone: one local maximum, the other pieces are padding.
  EXPECT_TRUE(out[0].pieces[0].active);
  EXPECT_FALSE(out[0].pieces[1].active);
  EXPECT_NEAR(out[0].frequency_hz, grid.back() / (2 * M_PI), 1e-9);
}

TEST(ClosedForm, SensitivityShortFormTakesTheTighterSideAtTheStep) {
  SmallLoopOptions o;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  SensitivityGoalConfig c;
  c.peak_db = 5.0;
  c.low_db = -21.2;
  c.low_frequency_hz = 0.05;
  const auto out = evaluate(*make_goal(c, arch), context);
  const double p = std::exp(-o.a * kSmallTs), q = p - o.k * (1 - p);
  const auto s_mag = [&](double w) { return std::sqrt(dist2(w, p) / dist2(w, q)); };
  // |S| rises with frequency: below the step its max is at 0.05 Hz, where
  // the -21.2 dB side holds; above it, at the grid's end.
  const double low = s_mag(2 * M_PI * 0.05) * std::pow(10.0, 21.2 / 20.0);
  const double high = s_mag(context.grid_rad_s().back()) * std::pow(10.0, -5.0 / 20.0);
  EXPECT_NEAR(out[0].value, std::max(low, high), 1e-12);
  EXPECT_GT(low, high);
  EXPECT_NEAR(out[0].frequency_hz, 0.05, 1e-12);
}

TEST(ClosedForm, SensitivityProfileMatchesDenseBruteForce) {
  SmallLoopOptions o;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  SensitivityGoalConfig c;
  c.profile = {{0.1, -12.0}, {1.0, -6.0}, {1.0, -2.0}, {10.0, 0.0}};
  const auto out = evaluate(*make_goal(c, arch), context);
  const BoundProfile bound(c.profile);
  const double p = std::exp(-o.a * kSmallTs), q = p - o.k * (1 - p);
  const auto f = [&](double w) {
    return std::sqrt(dist2(w, p) / dist2(w, q)) / std::pow(10.0, bound.gain_db(w / (2 * M_PI)) / 20.0);
  };
  const auto& grid = context.grid_rad_s();
  double brute = 0.0;
  for (double w : logspace(grid.front(), grid.back(), 100000)) brute = std::max(brute, f(w));
  for (double hz : {0.1, 1.0, 10.0}) brute = std::max(brute, f(2 * M_PI * hz));
  EXPECT_NEAR(out[0].value, brute, 1e-6 * brute);
  EXPECT_GE(out[0].value, brute * (1 - 1e-12));
}

TEST(ClosedForm, GainOfFeedforwardFilter) {
  SmallLoopOptions o;
  o.ff_a = -0.4;
  o.ff_b = 0.6;
  o.ff_c = 1.7;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  GainGoalConfig c;
  c.axes = {"axis"};
  c.bound_db = 3.0;
  const auto out = evaluate(*make_goal(c, arch), context);
  const auto& grid = context.grid_rad_s();
  double best = 0.0;
  for (double w : {grid.front(), grid.back()}) {
    best = std::max(best, o.ff_c * std::sqrt(dist2(w, o.ff_a) / dist2(w, o.ff_b)));
  }
  EXPECT_NEAR(out[0].value, best / std::pow(10.0, 3.0 / 20.0), 1e-12);
}

// u_ff of the feedforward realisation x+ = b x + in, out = c (b - a) x + c in.
std::vector<double> feedforward_response(const SmallLoopOptions& o, const std::vector<double>& in) {
  std::vector<double> out;
  double x = 0.0;
  for (double v : in) {
    out.push_back(o.ff_c * (o.ff_b - o.ff_a) * x + o.ff_c * v);
    x = o.ff_b * x + v;
  }
  return out;
}

double w_of(const SmallLoopOptions& o) { return 2 * M_PI * o.wn_hz; }
double ref_at(const SmallLoopOptions& o, double t) {
  const double w = w_of(o);
  return 1.0 - (1.0 + w * t) * std::exp(-w * t);
}
double rate_at(const SmallLoopOptions& o, double t) {
  const double w = w_of(o);
  return w * w * t * std::exp(-w * t);
}

TEST(ClosedForm, FeedforwardAuthorityIsTheSampledPeak) {
  SmallLoopOptions o;
  o.ff_a = 0.2;
  o.ff_b = 0.5;
  o.ff_c = 0.04;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  FeedforwardAuthorityGoalConfig c;
  c.axes = {"axis"};
  c.step_size = 2.0;
  const auto out = evaluate(*make_goal(c, arch), context);
  std::vector<double> rate;
  for (int k = 0; k <= 300; ++k) rate.push_back(c.step_size * rate_at(o, k * kSmallTs));
  double peak = 0.0;
  for (double u : feedforward_response(o, rate)) peak = std::max(peak, std::abs(u));
  EXPECT_NEAR(out[0].value, peak / 0.3, 1e-10);
  // The rate reference decays to zero: so does u_ff.
  EXPECT_NEAR(out[0].pieces.back().value, 0.0, 1e-12);
}

TEST(ClosedForm, FeedforwardAuthorityBoundsTheSteadyState) {
  SmallLoopOptions o;
  o.ff_on_ref = true;
  o.ff_a = 0.3;
  o.ff_b = 0.999;  // 10 s time constant: far from settled at 3 s
  o.ff_c = 0.002;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  FeedforwardAuthorityGoalConfig c;
  c.axes = {"axis"};
  c.actuator_lower = -2.0;
  c.actuator_upper = 2.0;  // limit 0.3 * 2 = 0.6
  const auto out = evaluate(*make_goal(c, arch), context);
  const double dc = o.ff_c * (1 - o.ff_a) / (1 - o.ff_b);
  EXPECT_NEAR(out[0].value, dc / 0.6, 1e-9);
  // Without the steady state: the last sample within the horizon.
  c.include_final_value = false;
  const auto within = evaluate(*make_goal(c, arch), context);
  std::vector<double> ref;
  for (int k = 0; k <= 300; ++k) ref.push_back(ref_at(o, k * kSmallTs));
  const std::vector<double> u = feedforward_response(o, ref);
  EXPECT_NEAR(within[0].value, std::abs(u.back()) / 0.6, 1e-10);
  EXPECT_LT(within[0].value, 0.5 * out[0].value);
}

TEST(ClosedForm, TrackingGapOfAnExactResponseIsZero) {
  SmallLoopOptions o;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  StepTrackingGoalConfig c;
  c.axes = {"exact"};
  const auto goal = make_goal(c, arch);
  EXPECT_FALSE(goal->hard());
  EXPECT_EQ(evaluate(*goal, context)[0].value, 0.0);
  // yy = g ref: gap = |g - 1| ||ref|| / ||1 - ref||.
  arch.set_parameter(arch.parameter_index("exact.k"), 1.2);
  double r2 = 0.0, d2 = 0.0;
  for (int k = 0; k <= 300; ++k) {
    const double r = ref_at(o, k * kSmallTs);
    r2 += r * r;
    d2 += (1 - r) * (1 - r);
  }
  EXPECT_NEAR(evaluate(*goal, context)[0].value, 0.2 * std::sqrt(r2 / d2), 1e-10);
  c.target_gap = 0.5;
  EXPECT_NEAR(evaluate(*make_goal(c, arch), context)[0].value, 0.4 * std::sqrt(r2 / d2), 1e-10);
}

TEST(ClosedForm, TrackingGapMatchesHandSimulation) {
  SmallLoopOptions o;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  StepTrackingGoalConfig c;
  c.axes = {"axis"};
  c.horizon_s = 2.0;
  const auto out = evaluate(*make_goal(c, arch), context);
  const double p = std::exp(-o.a * kSmallTs);
  std::vector<double> ref, rate;
  for (int k = 0; k <= 200; ++k) {
    ref.push_back(ref_at(o, k * kSmallTs));
    rate.push_back(rate_at(o, k * kSmallTs));
  }
  const std::vector<double> uff = feedforward_response(o, rate);
  double x = 0.0, e2 = 0.0, d2 = 0.0;
  for (int k = 0; k <= 200; ++k) {
    const double y = x;
    e2 += (y - ref[k]) * (y - ref[k]);
    d2 += (1 - ref[k]) * (1 - ref[k]);
    const double u = o.k * (ref[k] - y) + uff[k];
    x = p * x + (1 - p) * u;
  }
  EXPECT_NEAR(out[0].value, std::sqrt(e2 / d2), 1e-10);
}

// PI on the first-order plant: (z - 1)(z - p) + (1 - p)(kP (z - 1) + kI Ts) = 0,
// z^2 + b1 z + b0 = 0 with b1 = (1 - p) kP - 1 - p, b0 = p - (1 - p) kP + (1 - p) kI Ts.
TEST(ClosedForm, PolesOfPiLoop) {
  SmallLoopOptions o;
  o.pi = true;
  o.k = 2.0;
  o.ki = 20.0;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  const double p = std::exp(-o.a * kSmallTs);
  const double b1 = (1 - p) * o.k - 1 - p, b0 = p - (1 - p) * o.k + (1 - p) * o.ki * kSmallTs;
  ASSERT_LT(b1 * b1 - 4 * b0, 0.0);  // a complex pair
  const cd z(-0.5 * b1, 0.5 * std::sqrt(4 * b0 - b1 * b1));
  const cd s = std::log(z) / kSmallTs;

  StabilityGoalConfig st;  // min decay 0.01 1/s, scale 1 1/s
  const auto stab = evaluate(*make_goal(st, arch), context);
  // The pair is the slowest pole (the filter's double pole decays at 2 pi, the FF pole at 120 1/s).
  EXPECT_NEAR(stab[0].value, 1.0 + (s.real() + 0.01), 1e-9);

  PolesGoalConfig pc;
  pc.min_damping = 0.9;
  pc.max_frequency_rad_s = 200.0;
  const auto poles = evaluate(*make_goal(pc, arch), context);
  const double zeta = -s.real() / std::abs(s);
  EXPECT_NEAR(poles[0].pieces[0].value, 1.0 + 0.9 - zeta, 1e-9);               // damping: the pair
  EXPECT_NEAR(poles[0].pieces[3].value, std::abs(std::log(o.ff_b)) / kSmallTs / 200.0, 1e-9);  // FF pole
  EXPECT_NEAR(poles[0].value, std::max(1.9 - zeta, std::abs(std::log(o.ff_b)) / kSmallTs / 200.0),
              1e-9);
}

TEST(ClosedForm, ClassicalMarginsOfDelayedLoop) {
  SmallLoopOptions o;
  o.delay = true;
  o.k = 3.0;
  Architecture arch = small_loop(o);
  GoalContext context(arch);
  MarginsGoalConfig c;
  c.method = MarginsMethod::kClassical;
  c.peaks = 4;
  const auto out = evaluate(*make_goal(c, arch), context);
  const double p = std::exp(-o.a * kSmallTs);
  const LoopTransfer loop = [&](double w) {
    const cd z = std::polar(1.0, w * kSmallTs);
    return o.k * (1 - p) / ((z - p) * z);
  };
  const ClassicalMargins m = compute_classical_margins(loop, context.grid_rad_s(), kSmallTs);
  ASSERT_FALSE(m.phase_crossovers.empty());
  ASSERT_FALSE(m.gain_crossovers.empty());
  double expected = 0.0;
  for (const auto& x : m.phase_crossovers) expected = std::max(expected, 6.0 / std::abs(x.gain_margin_db));
  for (const auto& x : m.gain_crossovers) expected = std::max(expected, 45.0 / std::abs(x.phase_margin_deg));
  EXPECT_NEAR(out[0].value, expected, 1e-8 * expected);
  // Disk method on the same loop: alpha_required / alpha_loop.
  const DiskMargin disk = compute_disk_margin(loop, context.grid_rad_s(), kSmallTs);
  const auto out_disk = evaluate(*make_goal(MarginsGoalConfig{}, arch), context);
  EXPECT_NEAR(out_disk[0].value, required_disk_alpha(6, 45) / disk.alpha, 1e-8);
}

}  // namespace
}  // namespace aerotune
