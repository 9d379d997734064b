// The hybrid simulation against two independent references: the exact
// discrete (ZOH) closed loop at the sample instants while nothing saturates,
// and the closed-form response of a first-order plant under a saturated
// actuator (where the PI integrator's fixed point is known by hand).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/simulate.hpp"
#include "aerotune/sim/hybrid_simulation.hpp"
#include "support/diagram_builders.hpp"
#include "support/reference_problem.hpp"
#include "sim/sim_test_helpers.hpp"

namespace aerotune {
namespace {

using testing::first_order_pi;

int column(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  EXPECT_NE(it, names.end()) << name;
  return static_cast<int>(it - names.begin());
}

TEST(HybridSimulation, MatchesExactZohClosedLoopAtSamples) {
  const Architecture arch = testing::tuned_reference_architecture();
  const Diagram& d = arch.diagram();
  const int steps = 200;
  // Small commands on every axis so no actuator saturates.
  Eigen::MatrixXd exo = Eigen::MatrixXd::Zero(steps, d.inputs.size());
  for (std::size_t i = 0; i < d.inputs.size(); ++i) {
    for (int k = 5 + 7 * static_cast<int>(i); k < steps; ++k) exo(k, i) = 0.01 * (1.0 + i);
  }
  const std::vector<std::string> outs = {"phi", "theta", "hdot"};
  std::vector<std::string> watch = outs;
  for (const auto& a : d.plant_inputs) watch.push_back(a);
  const SimulationResult ref = simulate(arch.closed_loop(0, d.inputs, watch), exo);

  HybridSimulationOptions opt;
  opt.rtol = 1e-11;
  opt.atol = 1e-13;
  opt.points_per_sample = 1;
  const HybridSimulationResult r = simulate_hybrid(arch, 0, exo, opt);
  ASSERT_EQ(r.num_samples(), steps);
  ASSERT_EQ(r.t.size(), steps);
  EXPECT_GT(r.cvode_steps, 0);
  for (std::size_t w = 0; w < watch.size(); ++w) {
    const bool is_output = w < outs.size();
    const Eigen::VectorXd got = is_output ? r.outputs.col(column(r.output_names, watch[w]))
                                          : r.actuators.col(column(r.actuator_names, watch[w]));
    const double scale = ref.y.col(w).cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 1e-6) << watch[w] << ": the test must excite every watched signal";
    EXPECT_LT((got - ref.y.col(w)).cwiseAbs().maxCoeff() / scale, 1e-8) << watch[w];
    if (!is_output) {
      EXPECT_LT(got.cwiseAbs().maxCoeff(), 1.0) << watch[w] << " saturated";
    }
  }
  // The commands before saturation, against the linear closed loop too.
  const SimulationResult ref_cmd = simulate(arch.closed_loop(0, d.inputs, r.command_names), exo);
  EXPECT_LT((r.commands - ref_cmd.y).cwiseAbs().maxCoeff() / ref_cmd.y.cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_EQ(r.commands.cols(), static_cast<Eigen::Index>(d.plant_inputs.size()));
  EXPECT_EQ(r.integrators.cols(), 4);  // one PID/PI integrator per axis

  // A finer output grid leaves the sample rows unchanged, and the rows in
  // between differ from the held sample value (intersample motion is visible).
  opt.points_per_sample = 5;
  const HybridSimulationResult fine = simulate_hybrid(arch, 0, exo, opt);
  ASSERT_EQ(fine.t.size(), (steps - 1) * 5 + 1);
  EXPECT_NEAR(fine.t(7), 7 * 0.01 / 5, 1e-15);
  const Eigen::MatrixXd fine_samples = fine.at_samples(fine.outputs);
  EXPECT_LT((fine_samples - r.outputs).cwiseAbs().maxCoeff(),
            1e-9 * r.outputs.cwiseAbs().maxCoeff());
  const int phi = column(fine.output_names, "phi");
  EXPECT_GT(std::abs(fine.outputs(5 * 150 + 2, phi) - fine.outputs(5 * 150, phi)), 0.0);
}

// Static output feedback u = K y on x' = -x + w + u, y = x, with a
// performance output z = r u that has direct feedthrough but is not read by
// the controller: the simulation runs, and at the samples
// x[k+1] = e^-Ts x[k] + (1 - e^-Ts)(w + K x[k]) exactly (ZOH). A measured
// output with feedthrough is refused by name.
TEST(HybridSimulation, FeedthroughOnlyOnUnmeasuredOutputs) {
  const double ts = 0.01, k = -2.0, r = 0.5;
  Eigen::MatrixXd a(1, 1), b(1, 2), c(2, 1), d = Eigen::MatrixXd::Zero(2, 2);
  a << -1.0;
  b << 1.0, 1.0;
  c << 0.0, 1.0;
  d(0, 1) = r;  // z1 = r u1
  const Architecture arch = testing::static_output_feedback(StateSpace(a, b, c, d), 1, 1, 1, 1, ts, k);
  const int steps = 50;
  const Eigen::MatrixXd exo = Eigen::MatrixXd::Ones(steps, 1);
  HybridSimulationOptions opt;
  opt.rtol = 1e-11;
  opt.atol = 1e-13;
  opt.points_per_sample = 1;
  const HybridSimulationResult res = simulate_hybrid(arch, 0, exo, opt);
  const int y = column(res.output_names, "y1");
  const double p = std::exp(-ts);
  double x = 0.0;
  for (int i = 0; i < steps; ++i) {
    EXPECT_NEAR(res.outputs(i, y), x, 1e-9) << i;
    x = p * x + (1.0 - p) * (1.0 + k * x);
  }
  EXPECT_GT(std::abs(x), 0.1);  // excited

  Eigen::MatrixXd c2(2, 1), d2 = d;
  c2 << 0.0, 1.0;
  d2(1, 1) = 0.1;  // y1 = x + 0.1 u1: measured, with feedthrough
  const Architecture measured =
      testing::static_output_feedback(StateSpace(a, b, c2, d2), 1, 1, 1, 1, ts, k);
  try {
    simulate_hybrid(measured, 0, exo, opt);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("measured output 'y1' depends on input 'u1'"),
              std::string::npos)
        << e.what();
  }
}

// r = 2 is beyond authority (y -> 1 at u = 1): u stays at the limit, so
// y(t) = 1 - exp(-t) exactly, between samples too. With back-calculation the
// integrator settles where kI e + kaw (1 - kP e - xI) = 0 with e -> 1:
// xI* = 1 - kP + kI / kaw = 0.7; without it xI grows like kI t.
TEST(HybridSimulation, SaturatedActuatorAndAntiWindup) {
  HybridSimulationOptions opt;
  opt.rtol = 1e-12;
  opt.atol = 1e-14;
  opt.points_per_sample = 4;
  opt.duration = 10.0;
  const Eigen::MatrixXd exo = Eigen::MatrixXd::Constant(1, 1, 2.0);  // held for the whole run
  const HybridSimulationResult r = simulate_hybrid(first_order_pi(10.0), 0, exo, opt);
  ASSERT_EQ(r.num_samples(), 1001);
  ASSERT_EQ(r.integrator_names.size(), 1u);
  ASSERT_EQ(r.command_names, std::vector<std::string>{"uc"});
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    ASSERT_NEAR(r.actuators(i, 0), 1.0, 1e-15) << "t = " << r.t(i);
    ASSERT_GE(r.commands(i, 0), 1.0 - 1e-15) << "t = " << r.t(i);
    ASSERT_NEAR(r.outputs(i, 0), 1.0 - std::exp(-r.t(i)), 1e-8) << "t = " << r.t(i);
  }
  const Eigen::Index last = r.t.size() - 1;
  EXPECT_NEAR(r.integrators(last, 0), 0.7, 1e-3);
  EXPECT_NEAR(r.commands(last, 0), 1.2, 1e-3);
  // The contrast: no back-calculation, the integral of kI e ~ 2 * 10 winds up.
  const HybridSimulationResult w = simulate_hybrid(first_order_pi(0.0), 0, exo, opt);
  EXPECT_GT(w.integrators(last, 0), 15.0);
}

// The rate limit bounds the change of the held plant input per sample.
TEST(HybridSimulation, RateLimitActsOnHeldActuator) {
  HybridSimulationOptions opt;
  opt.points_per_sample = 1;
  opt.duration = 1.0;
  opt.actuator_rate_limit = {2.0};  // 0.02 per 10 ms sample
  const Eigen::MatrixXd exo = Eigen::MatrixXd::Constant(1, 1, 2.0);
  const HybridSimulationResult r = simulate_hybrid(first_order_pi(10.0), 0, exo, opt);
  // Ramp 0.02 k until the saturation limit 1 is reached at k = 50.
  for (int k = 0; k <= 100; ++k) {
    ASSERT_NEAR(r.actuators(k, 0), std::min(1.0, 0.02 * (k + 1)), 1e-12) << k;
  }
}

// Recorded diagram signals are the controller's values at the sample, held
// in between: e = r - y(t_k), and uc equals the pre-saturation command.
TEST(HybridSimulation, RecordsNamedSignalsAtSamples) {
  HybridSimulationOptions opt;
  opt.points_per_sample = 3;
  opt.duration = 0.5;
  opt.record_signals = {"e", "uc"};
  const Eigen::MatrixXd exo = Eigen::MatrixXd::Constant(1, 1, 0.4);
  const HybridSimulationResult r = simulate_hybrid(first_order_pi(10.0), 0, exo, opt);
  ASSERT_EQ(r.signal_names, opt.record_signals);
  ASSERT_EQ(r.signals.rows(), r.t.size());
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    const Eigen::Index sample_row = i - i % 3;
    ASSERT_NEAR(r.signals(i, 0), 0.4 - r.outputs(sample_row, 0), 1e-15) << "row " << i;
    ASSERT_EQ(r.signals(i, 1), r.commands(i, 0)) << "row " << i;
  }
  EXPECT_GT(std::abs(r.signals(30, 0) - r.signals(0, 0)), 0.01);  // it moves
  opt.record_signals = {"ee"};
  EXPECT_THROW(simulate_hybrid(first_order_pi(10.0), 0, exo, opt), InputError);
}

TEST(HybridSimulation, BadOptionsAndInputsAreRefused) {
  HybridSimulationOptions opt;
  opt.points_per_sample = 0;
  EXPECT_THROW(opt.validate(), InputError);
  opt = {};
  opt.rtol = -1.0;
  EXPECT_THROW(opt.validate(), InputError);
  opt = {};
  opt.actuator_rate_limit = {0.0};
  EXPECT_THROW(opt.validate(), InputError);
  const Architecture arch = first_order_pi(10.0);
  EXPECT_THROW(simulate_hybrid(arch, 0, Eigen::MatrixXd::Zero(5, 2)), InputError);
  EXPECT_THROW(simulate_hybrid(arch, 1, Eigen::MatrixXd::Zero(5, 1)), InputError);
  opt = {};
  opt.actuator_rate_limit = {1.0, 1.0};
  EXPECT_THROW(simulate_hybrid(arch, 0, Eigen::MatrixXd::Zero(5, 1), opt), InputError);
}

}  // namespace
}  // namespace aerotune
