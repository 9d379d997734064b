// The discrete controller stepped against the plant must reproduce the
// closed-loop realisation exactly while no actuator saturates, and must stop
// the integrator from winding up when one does.
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/lti/simulate.hpp"
#include "aerotune/sim/discrete_controller.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

// Plant stepped in discrete time beside the controller.
Eigen::MatrixXd run_loop(const Architecture& arch, int model, const Eigen::MatrixXd& exo,
                         const std::vector<int>& watch, DiscreteController& ctrl) {
  const StateSpace& p = arch.plant(model).realization();
  const auto& in_ch = arch.plant_input_channels(model);
  const auto& out_ch = arch.plant_output_channels(model);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p.num_states());
  Eigen::VectorXd u_full = Eigen::VectorXd::Zero(p.num_inputs());
  Eigen::VectorXd meas(out_ch.size()), act(in_ch.size());
  Eigen::MatrixXd log(exo.rows(), watch.size());
  ctrl.reset();
  for (Eigen::Index k = 0; k < exo.rows(); ++k) {
    const Eigen::VectorXd y = p.c() * x;
    for (std::size_t j = 0; j < out_ch.size(); ++j) meas(j) = y(out_ch[j]);
    ctrl.step(exo.row(k).transpose(), meas, act);
    for (std::size_t i = 0; i < in_ch.size(); ++i) u_full(in_ch[i]) = act(i);
    for (std::size_t w = 0; w < watch.size(); ++w) log(k, w) = ctrl.signals()(watch[w]);
    x = p.a() * x + p.b() * u_full;
  }
  return log;
}

TEST(DiscreteController, MatchesClosedLoopRealizationWhileUnsaturated) {
  Architecture arch = testing::reference_architecture();
  const std::vector<std::pair<const char*, double>> gains = {
      {"roll.kP", 0.35}, {"roll.kI", 0.2},  {"roll.kD", 0.06},  {"roll.c", 0.02},
      {"pitch.kP", 0.5}, {"pitch.kI", 0.3}, {"pitch.kD", 0.1},  {"yaw.kP", 0.6},
      {"yaw.kI", 0.2},   {"yaw.kD", 0.1},   {"heave.kP", 0.05}, {"heave.kI", 0.02}};
  for (const auto& [name, v] : gains) arch.set_parameter(arch.parameter_index(name), v);
  const Diagram& d = arch.diagram();
  const int steps = 300;
  // Small commands on every axis so no actuator saturates.
  Eigen::MatrixXd exo = Eigen::MatrixXd::Zero(steps, d.inputs.size());
  for (std::size_t i = 0; i < d.inputs.size(); ++i) {
    for (int k = 10 + 7 * static_cast<int>(i); k < steps; ++k) exo(k, i) = 0.01 * (1.0 + i);
  }
  const std::vector<std::string> watch_names = {"phi", "theta", "hdot", "dlat", "dlon", "dcol", "roll.u_ff"};
  std::vector<int> watch;
  for (const auto& n : watch_names) watch.push_back(arch.signal_index(n));
  DiscreteController ctrl(arch);
  const StateSpace cl = arch.closed_loop(0, d.inputs, watch_names);
  const SimulationResult ref = simulate(cl, exo);
  const Eigen::MatrixXd got = run_loop(arch, 0, exo, watch, ctrl);
  for (std::size_t w = 0; w < watch.size(); ++w) {
    const double scale = std::max(1e-12, ref.y.col(w).cwiseAbs().maxCoeff());
    EXPECT_LT((got.col(w) - ref.y.col(w)).cwiseAbs().maxCoeff() / scale, 1e-10) << watch_names[w];
    if (w >= 3 && w <= 5) {
      EXPECT_LT(got.col(w).cwiseAbs().maxCoeff(), 1.0) << "saturated";
    }
  }
}

// A saturated actuator with back-calculation: the integrator state stays
// bounded (it settles where kI e + kaw excess = 0) instead of growing with t.
TEST(DiscreteController, BackCalculationStopsIntegratorWindup) {
  Architecture arch = testing::reference_architecture();
  arch.set_parameter(arch.parameter_index("heave.kP"), 0.05);
  arch.set_parameter(arch.parameter_index("heave.kI"), 0.5);
  const Diagram& d = arch.diagram();
  const int steps = 400;
  Eigen::MatrixXd exo = Eigen::MatrixXd::Zero(steps, d.inputs.size());
  const auto it = std::find(d.inputs.begin(), d.inputs.end(), "heave.cmd");
  ASSERT_NE(it, d.inputs.end());
  const int col = static_cast<int>(it - d.inputs.begin());
  exo.col(col).setConstant(1e3);  // a climb-rate command far beyond authority
  const std::vector<int> watch = {arch.signal_index("dcol"), arch.signal_index("heave.u_fb"),
                                  arch.signal_index("heave.aw")};
  // Open loop on the measurement side: zero measurements, so e = ref.
  const auto run = [&](double kaw, double& u_fb_mid, double& u_fb_late) {
    arch.set_parameter(arch.parameter_index("heave.kaw"), kaw);
    DiscreteController ctrl(arch);
    Eigen::VectorXd meas = Eigen::VectorXd::Zero(d.plant_outputs.size());
    Eigen::VectorXd act(d.plant_inputs.size());
    for (int k = 0; k < steps; ++k) {
      ctrl.step(exo.row(k).transpose(), meas, act);
      EXPECT_LE(std::abs(act(3)), 1.0 + 1e-15);
      EXPECT_GT(k < 5 ? 1.0 : act(3), 0.999);
      if (k == 200) u_fb_mid = ctrl.signals()(watch[1]);
      if (k == steps - 1) u_fb_late = ctrl.signals()(watch[1]);
    }
  };
  double mid = 0.0, late = 0.0;
  run(10.0, mid, late);
  // With back-calculation u_fb settles: the late value equals the mid value to 1 %.
  EXPECT_NEAR(late, mid, 0.01 * std::abs(mid));
  // Without it the integral keeps growing by Ts kI e per sample (the contrast
  // that makes the check above meaningful).
  run(0.0, mid, late);
  EXPECT_GT(late - mid, 0.5 * 199 * 0.01 * 0.5 * 1e3);
}

}  // namespace
}  // namespace aerotune
