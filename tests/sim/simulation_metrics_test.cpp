// Simulation metrics against closed forms (first- and second-order
// responses sampled so the crossing lands on a sample, a hand-counted
// saturation record) and against a second path (the exact discrete closed
// loop through lti's step metrics).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/simulate.hpp"
#include "aerotune/lti/step_metrics.hpp"
#include "aerotune/sim/manoeuvre_simulation.hpp"
#include "aerotune/sim/simulation_metrics.hpp"
#include "support/reference_problem.hpp"
#include "sim/sim_test_helpers.hpp"

namespace aerotune {
namespace {


// Rows t = k dt, k = 0..n-1; a command of `amplitude` from row k0 on and the
// first-order response y = A (1 - exp(-(t - t0) / tau)) to it.
struct FirstOrderRecord {
  Eigen::VectorXd t, command, y;
};
FirstOrderRecord first_order(double dt, int n, int k0, double amplitude, double tau) {
  FirstOrderRecord r;
  r.t = Eigen::VectorXd::LinSpaced(n, 0.0, dt * (n - 1));
  r.command = Eigen::VectorXd::Zero(n);
  r.y = Eigen::VectorXd::Zero(n);
  for (int k = k0; k < n; ++k) {
    r.command[k] = amplitude;
    r.y[k] = amplitude * (1.0 - std::exp(-(r.t[k] - r.t[k0]) / tau));
  }
  return r;
}

// t90 = tau ln 10 (a sample lands on it), settling (2 %) = tau ln 50, no
// overshoot; times from the step, whatever its sign.
TEST(SimulationMetrics, FirstOrderStepClosedForm) {
  const double tau = 0.5;
  const double dt = tau * std::log(10.0) / 400.0;  // sample 400 after the step is t90
  for (const double amplitude : {0.3, -0.3}) {
    const FirstOrderRecord r = first_order(dt, 4000, 250, amplitude, tau);
    const FirstStepMetrics s = first_step_metrics(r.t, r.command, r.y);
    ASSERT_TRUE(s.found);
    EXPECT_DOUBLE_EQ(s.time_s, 250 * dt);
    EXPECT_DOUBLE_EQ(s.end_s, 3999 * dt);
    EXPECT_EQ(s.from, 0.0);
    EXPECT_EQ(s.to, amplitude);
    EXPECT_NEAR(s.metrics.t90_s, tau * std::log(10.0), 1e-12);
    // Linear interpolation between samples of a convex decay: the crossing
    // is late by at most ~dt^2 / (8 tau) = 2e-6 s.
    EXPECT_NEAR(s.metrics.settling_time_s, tau * std::log(50.0), dt * dt / (4.0 * tau));
    EXPECT_EQ(s.metrics.overshoot_pct, 0.0);
  }
}

// Underdamped second order: overshoot 100 exp(-pi zeta / sqrt(1 - zeta^2))
// at t_p = pi / wd (a sample lands on it).
TEST(SimulationMetrics, SecondOrderOvershootClosedForm) {
  const double zeta = 0.3, wn = 4.0;
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  const double tp = kPi / wd;
  const double dt = tp / 500.0;
  const int n = 5000, k0 = 100;
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, dt * (n - 1));
  Eigen::VectorXd command = Eigen::VectorXd::Zero(n), y = Eigen::VectorXd::Zero(n);
  for (int k = k0; k < n; ++k) {
    const double s = t[k] - t[k0];
    command[k] = 2.0;
    y[k] = 2.0 *
           (1.0 - std::exp(-zeta * wn * s) *
                      (std::cos(wd * s) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * s)));
  }
  const FirstStepMetrics m = first_step_metrics(t, command, y);
  ASSERT_TRUE(m.found);
  EXPECT_NEAR(m.metrics.overshoot_pct, 100.0 * std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta)),
              1e-9);
  EXPECT_NEAR(m.metrics.peak_time_s, tp, 1e-12);
  EXPECT_TRUE(std::isfinite(m.metrics.settling_time_s));
}

// A doublet's first step is measured over its first pulse only: the window
// ends where the command reverses.
TEST(SimulationMetrics, DoubletFirstPulseWindow) {
  const double dt = 0.001;
  const int n = 4001;  // 0..4 s; +A from 1 s, -A from 2 s, 0 from 3 s
  for (const double tau : {0.2, 1.0}) {
    Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, 4.0);
    Eigen::VectorXd command = Eigen::VectorXd::Zero(n), y = Eigen::VectorXd::Zero(n);
    const double a = 0.25;
    for (int k = 1000; k < 2000; ++k) command[k] = a;
    for (int k = 2000; k < 3000; ++k) command[k] = -a;
    // y' = (command - y) / tau, exact for the held command.
    for (int k = 1; k < n; ++k) {
      const double e = std::exp(-dt / tau);
      y[k] = e * y[k - 1] + (1.0 - e) * command[k - 1];
    }
    const FirstStepMetrics m = first_step_metrics(t, command, y);
    ASSERT_TRUE(m.found);
    EXPECT_NEAR(m.time_s, 1.0, 1e-12);
    EXPECT_NEAR(m.end_s, 2.0, 1e-12);
    EXPECT_EQ(m.to, a);
    if (tau < 0.5) {
      EXPECT_NEAR(m.metrics.t90_s, tau * std::log(10.0), 1e-6);
      EXPECT_NEAR(m.metrics.settling_time_s, tau * std::log(50.0), 1e-6);
    } else {
      // 1 - exp(-1) = 63 % at the reversal: neither reached within the pulse.
      EXPECT_TRUE(std::isinf(m.metrics.t90_s));
      EXPECT_TRUE(std::isinf(m.metrics.settling_time_s));
    }
  }
}

TEST(SimulationMetrics, NoStepIsNotMeasured) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(50, 0.0, 0.49);
  EXPECT_FALSE(first_step_metrics(t, Eigen::VectorXd::Zero(50), t).found);
  // A ramp changes at every row: no level is held.
  EXPECT_FALSE(first_step_metrics(t, t.array() + 1.0, t).found);
  EXPECT_THROW(first_step_metrics(t, Eigen::VectorXd::Zero(49), t), InputError);
  SimulationMetricsOptions bad;
  bad.settling_band_fraction = 0.0;
  EXPECT_THROW(first_step_metrics(t, t, t, bad), InputError);
}

// Range [-0.5, 1.5]: centre 0.5, half-width 1. Saturated rows (command
// outside the range, the last row has no interval): 1 (0.2 s), 3 (0.25 s),
// 5 (0.2 s); row 2 sits on the limit and row 6 on the lower one.
TEST(SimulationMetrics, ActuatorUseOnConstructedRecord) {
  Eigen::VectorXd t(8), command(8);
  t << 0.0, 0.1, 0.3, 0.35, 0.6, 1.0, 1.2, 1.5;
  command << 0.0, 2.0, 1.5, -0.6, 0.2, 1.6, -0.5, 3.0;
  const Eigen::VectorXd applied = command.cwiseMax(-0.5).cwiseMin(1.5);
  const ActuatorUse u = actuator_use(t, applied, command, -0.5, 1.5);
  EXPECT_NEAR(u.time_saturated_s, 0.65, 1e-15);
  EXPECT_EQ(u.peak_fraction, 1.0);
  EXPECT_EQ(u.peak_time_s, 0.1);
  EXPECT_EQ(u.peak_command_fraction, 2.5);
  EXPECT_THROW(actuator_use(t, applied, command, 1.0, 1.0), InputError);
  EXPECT_THROW(actuator_use(t, applied.head(7), command, -1.0, 1.0), InputError);
}

// Within authority (r = 0.5) nothing saturates and the hybrid run's t90 at
// the samples equals that of the exact discrete closed loop; beyond it
// (r = 2) the actuator sits on its limit for the whole run.
TEST(SimulationMetrics, FirstOrderPiLoopAgainstExactClosedLoop) {
  const Architecture arch = testing::first_order_pi(10.0);
  HybridSimulationOptions opt;
  opt.points_per_sample = 1;
  opt.rtol = 1e-11;
  opt.atol = 1e-13;
  opt.duration = 10.0;
  Eigen::MatrixXd exo = Eigen::MatrixXd::Zero(1001, 1);
  exo.bottomRows(901).setConstant(0.5);  // step at t = 1 s
  const SimulationMetrics m = simulation_metrics(arch, simulate_hybrid(arch, 0, exo, opt), "y");
  const SimulationResult lin = simulate(arch.closed_loop(0, {"r"}, {"y", "u"}), exo);
  StepMetricsOptions o;
  const StepMetrics want = step_metrics(lin.t.tail(901).array() - 1.0, lin.y.col(0).tail(901),
                                        lin.y.col(1).tail(901), 0.5, o);
  ASSERT_TRUE(m.step.found);
  EXPECT_NEAR(m.step.time_s, 1.0, 1e-12);
  ASSERT_TRUE(std::isfinite(want.t90_s));
  ASSERT_TRUE(std::isfinite(want.settling_time_s));
  ASSERT_GT(want.overshoot_pct, 1.0);  // zeta ~ 0.5: the comparison is not 0 == 0
  EXPECT_NEAR(m.step.metrics.t90_s, want.t90_s, 1e-6);
  EXPECT_NEAR(m.step.metrics.overshoot_pct, want.overshoot_pct, 1e-5);
  EXPECT_NEAR(m.step.metrics.settling_time_s, want.settling_time_s, 1e-6);
  ASSERT_EQ(m.actuators.size(), 1u);
  EXPECT_EQ(m.actuators[0].name, "u");
  EXPECT_EQ(m.actuators[0].command, "uc");
  EXPECT_EQ(m.largest_actuator, 0);
  EXPECT_NEAR(m.peak_actuator, want.peak_actuator, 1e-7);
  EXPECT_LT(m.peak_actuator, 1.0);
  EXPECT_EQ(m.actuators[0].use.time_saturated_s, 0.0);
  EXPECT_TRUE(m.coupling.empty());

  exo.bottomRows(901).setConstant(2.0);
  const SimulationMetrics sat = simulation_metrics(arch, simulate_hybrid(arch, 0, exo, opt), "y");
  EXPECT_EQ(sat.peak_actuator, 1.0);
  EXPECT_GT(sat.actuators[0].use.peak_command_fraction, 1.1);  // -> 1.2 (hybrid test)
  // Saturated from the first sample after the step (at the step itself
  // kP e = 1 is on the limit) to the end: 9 s less at most one sample.
  EXPECT_GE(sat.actuators[0].use.time_saturated_s, 9.0 - 0.01 - 1e-9);
  EXPECT_LE(sat.actuators[0].use.time_saturated_s, 9.0 + 1e-9);
  EXPECT_TRUE(std::isinf(sat.step.metrics.t90_s));  // y -> 1, never 90 % of 2
  EXPECT_THROW(simulation_metrics(arch, simulate_hybrid(arch, 0, exo, opt), "z"), InputError);
}

// The sweep's entry point on the reference architecture: a small roll step
// against the exact discrete closed loop (t90, peak actuator) and the other
// axes' largest excursion (cross-coupling) against the same closed loop.
TEST(SimulationMetrics, StepSimulationMetricsOnReferenceArchitecture) {
  const Architecture arch = testing::tuned_reference_architecture();
  const double step = 0.01;  // rad: far from saturation
  const double duration = 3.0;
  const SimulationMetrics m = step_simulation_metrics(arch, 0, "roll", step, duration);
  const int n = 301;
  const Eigen::MatrixXd exo = Eigen::MatrixXd::Constant(n, 1, step);
  const SimulationResult lin =
      simulate(arch.closed_loop(0, {"roll.cmd"},
                                {"phi", "theta", "psi", "hdot", "dlat", "dlon", "dped", "dcol"}),
               exo);
  const StepMetrics want = step_metrics(lin.t, lin.y.col(0), lin.y.col(4), step);
  ASSERT_TRUE(std::isfinite(want.t90_s));
  EXPECT_NEAR(m.step.metrics.t90_s, want.t90_s, 1e-6);
  EXPECT_NEAR(m.peak_actuator, want.peak_actuator, 1e-8);
  EXPECT_EQ(m.actuators[m.largest_actuator].name, "dlat");
  ASSERT_EQ(m.coupling.size(), 3u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(m.coupling[c].controlled, std::vector<std::string>({"theta", "psi", "hdot"})[c]);
    const double peak = lin.y.col(1 + c).cwiseAbs().maxCoeff();
    ASSERT_GT(peak, 1e-9) << m.coupling[c].axis << ": the roll step must disturb it";
    // CVODE at the default tolerances (rtol 1e-8) on a small coupled signal.
    EXPECT_NEAR(m.coupling[c].peak, peak, 1e-5 * peak) << m.coupling[c].axis;
  }
  for (const auto& a : m.actuators) EXPECT_EQ(a.use.time_saturated_s, 0.0) << a.name;
}

}  // namespace
}  // namespace aerotune
