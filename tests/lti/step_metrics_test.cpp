// Step metrics against closed-form responses sampled finely.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/step_metrics.hpp"

namespace aerotune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Record {
  Eigen::VectorXd t, y;
};
Record sample(const std::function<double(double)>& f, double t_end, double dt) {
  const int n = static_cast<int>(std::round(t_end / dt)) + 1;
  Record r{Eigen::VectorXd::LinSpaced(n, 0.0, (n - 1) * dt), Eigen::VectorXd(n)};
  for (int k = 0; k < n; ++k) r.y[k] = f(r.t[k]);
  return r;
}

// x with 1 - (1 + x) e^{-x} = level: the critically damped step's crossing
// of `level`, times wn (bisection; the step is monotone in x >= 0).
double critically_damped_crossing(double level) {
  double lo = 0.0, hi = 50.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (1 - (1 + mid) * std::exp(-mid) < level ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(StepMetrics, FirstOrderStepInClosedForm) {
  // y = 1 - e^{-t/tau}: y reaches f at t = -tau ln(1 - f).
  const double tau = 0.3;
  const Record r = sample([tau](double t) { return 1 - std::exp(-t / tau); }, 5 * tau, 2e-4 * tau);
  const StepMetrics m = step_metrics(r.t, r.y, 1.0);
  // Linear interpolation error is about dt^2 / (8 tau).
  EXPECT_NEAR(m.t90_s, tau * std::log(10.0), 1e-8 * tau);
  EXPECT_NEAR(m.rise_time_s, tau * std::log(9.0), 1e-8 * tau);
  EXPECT_NEAR(m.settling_time_s, tau * std::log(50.0), 1e-8 * tau);
  EXPECT_EQ(m.overshoot_pct, 0.0);
  EXPECT_EQ(m.peak_time_s, r.t[r.t.size() - 1]);  // monotone: the last sample is the peak
  EXPECT_EQ(m.final_value, 1.0);

  StepMetricsOptions five_percent;
  five_percent.settling_band_fraction = 0.05;
  EXPECT_NEAR(step_metrics(r.t, r.y, 1.0, five_percent).settling_time_s, tau * std::log(20.0),
              1e-8 * tau);
}

TEST(StepMetrics, CoarseSamplingIsInterpolatedNotRounded) {
  // At dt = tau / 10 the samples around t90 = 2.3026 tau are 0.1 tau apart;
  // interpolation is good to dt^2 / (8 tau) ~ 1.3e-3 tau.
  const double tau = 1.0;
  const Record r = sample([tau](double t) { return 1 - std::exp(-t / tau); }, 10 * tau, 0.1 * tau);
  const StepMetrics m = step_metrics(r.t, r.y, 1.0);
  EXPECT_NEAR(m.t90_s, tau * std::log(10.0), 1.5e-3 * tau);
  EXPECT_GT(std::abs(m.t90_s - 2.4 * tau), 0.05 * tau);  // not the next sample
}

TEST(StepMetrics, CriticallyDampedSecondOrderT90) {
  // y = 1 - (1 + wn t) e^{-wn t}: t90 = 3.8897 / wn (the reference file's check).
  const double wn = 2 * kPi * 1.3;
  const Record r =
      sample([wn](double t) { return 1 - (1 + wn * t) * std::exp(-wn * t); }, 3.0, 5e-5);
  const StepMetrics m = step_metrics(r.t, r.y, 1.0);
  EXPECT_NEAR(m.t90_s * wn, 3.8897, 5e-5);
  // Interpolation error about dt^2 |y''| / (8 |y'|), below 1e-7 in wn t.
  EXPECT_NEAR(m.t90_s * wn, critically_damped_crossing(0.9), 1e-7);
  EXPECT_NEAR(m.rise_time_s * wn, critically_damped_crossing(0.9) - critically_damped_crossing(0.1),
              1e-7);
  EXPECT_NEAR(m.settling_time_s * wn, critically_damped_crossing(0.98), 1e-7);
  EXPECT_EQ(m.overshoot_pct, 0.0);
  EXPECT_NEAR(m.t90_s, 0.476, 5e-4);  // 1.3 Hz, as tabulated in the reference file
}

TEST(StepMetrics, UnderdampedSecondOrderOvershootAndPeak) {
  // Peak at t = pi / wd with overshoot exp(-pi zeta / sqrt(1 - zeta^2)).
  const double wn = 3.0, zeta = 0.3, wd = wn * std::sqrt(1 - zeta * zeta);
  auto y = [=](double t) {
    return 1 - std::exp(-zeta * wn * t) *
                   (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
  };
  const Record r = sample(y, 8.0, 2e-4);
  const StepMetrics m = step_metrics(r.t, r.y, 1.0);
  const double overshoot = std::exp(-kPi * zeta / std::sqrt(1 - zeta * zeta));
  EXPECT_NEAR(m.overshoot_pct, 100 * overshoot, 1e-5);
  EXPECT_NEAR(m.peak_value, 1 + overshoot, 1e-7);
  EXPECT_NEAR(m.peak_time_s, kPi / wd, 2e-4);  // the sample nearest the peak
  // Settling: the response's last exit from the 2 % band is where it
  // crosses 1 +- 0.02 for the last time; y there is on the band edge.
  EXPECT_NEAR(std::abs(y(m.settling_time_s) - 1), 0.02, 1e-8);
  for (double t = m.settling_time_s + 1e-3; t < 8.0; t += 1e-3) {
    ASSERT_LE(std::abs(y(t) - 1), 0.02) << t;
  }
  EXPECT_GT(std::abs(y(m.settling_time_s - 1e-6) - 1), 0.02);  // just outside before it
}

TEST(StepMetrics, NegativeStepAndNonzeroInitialValue) {
  // From 2 down to -1: the same shape as a unit first-order step.
  const double tau = 0.5;
  const Record r =
      sample([tau](double t) { return 2 - 3 * (1 - std::exp(-t / tau)); }, 5 * tau, 1e-4);
  StepMetricsOptions options;
  options.initial_value = 2.0;
  const StepMetrics m = step_metrics(r.t, r.y, -1.0, options);
  EXPECT_NEAR(m.t90_s, tau * std::log(10.0), 1e-7);
  EXPECT_NEAR(m.rise_time_s, tau * std::log(9.0), 1e-7);
  EXPECT_EQ(m.overshoot_pct, 0.0);
  EXPECT_NEAR(m.peak_value, r.y.minCoeff(), 0.0);
}

TEST(StepMetrics, NeverReachingAndNeverSettlingAreInfinite) {
  // Reaches only half of the reference's final value.
  const Record half = sample([](double t) { return 0.5 * (1 - std::exp(-t)); }, 10.0, 1e-3);
  const StepMetrics m = step_metrics(half.t, half.y, 1.0);
  EXPECT_EQ(m.t90_s, kInf);
  EXPECT_EQ(m.rise_time_s, kInf);
  EXPECT_EQ(m.settling_time_s, kInf);
  EXPECT_EQ(m.overshoot_pct, 0.0);

  // Undamped oscillation 1 - cos t: 100 % overshoot, never settles.
  const Record ring = sample([](double t) { return 1 - std::cos(t); }, 20.0, 1e-3);
  const StepMetrics o = step_metrics(ring.t, ring.y, 1.0);
  EXPECT_EQ(o.settling_time_s, kInf);
  EXPECT_NEAR(o.overshoot_pct, 100.0, 1e-4);
  EXPECT_NEAR(o.t90_s, std::acos(0.1), 1e-6);  // 1 - cos t = 0.9
  // The peaks at pi, 3 pi, ... are equal: any of them, to the sampling.
  EXPECT_NEAR(std::remainder(o.peak_time_s - kPi, 2 * kPi), 0.0, 1e-3);
}

TEST(StepMetrics, ActuatorPeakIsTheLargestMagnitude) {
  // u = -3 t e^{-t}: |u| peaks at t = 1 with 3/e; y is a first-order step.
  const Record r = sample([](double t) { return 1 - std::exp(-t); }, 10.0, 1e-3);
  Eigen::VectorXd u(r.t.size());
  for (Eigen::Index k = 0; k < u.size(); ++k) u[k] = -3 * r.t[k] * std::exp(-r.t[k]);
  const StepMetrics m = step_metrics(r.t, r.y, u, 1.0);
  EXPECT_NEAR(m.peak_actuator, 3 / std::exp(1.0), 1e-6);
  EXPECT_NEAR(m.peak_actuator_time_s, 1.0, 1e-3);
  EXPECT_TRUE(std::isnan(step_metrics(r.t, r.y, 1.0).peak_actuator));

  // A column of a simulation-style matrix passes without a copy.
  Eigen::MatrixXd y2(r.t.size(), 2);
  y2.col(0) = u;
  y2.col(1) = r.y;
  EXPECT_EQ(step_metrics(r.t, y2.col(1), y2.col(0), 1.0).t90_s, m.t90_s);
}

TEST(StepMetrics, BadInputIsReported) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(5, 0.0, 1.0);
  const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(5, 0.0, 1.0);
  EXPECT_THROW(step_metrics(t, y.head(4), 1.0), InputError);
  EXPECT_THROW(step_metrics(t.head(1), y.head(1), 1.0), InputError);
  EXPECT_THROW(step_metrics(t.reverse(), y, 1.0), InputError);
  EXPECT_THROW(step_metrics(t, y, 0.0), InputError);  // no step
  Eigen::VectorXd bad = y;
  bad[2] = std::nan("");
  EXPECT_THROW(step_metrics(t, bad, 1.0), InputError);
  EXPECT_THROW(step_metrics(t, y, y.head(3), 1.0), InputError);
  StepMetricsOptions options;
  options.rise_low_fraction = 0.95;
  EXPECT_THROW(step_metrics(t, y, 1.0, options), InputError);
}

}  // namespace
}  // namespace aerotune
