// Fixtures for the goal tests: a small loop with closed forms, parameter
// points of the reference architecture, and a finite-difference check of
// every goal's piece gradients.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/blocks/factory.hpp"
#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "support/diagram_builders.hpp"
#include "support/reference_problem.hpp"

namespace aerotune::testing {

constexpr double kSmallTs = 0.01;


struct SmallLoopOptions {
  double a = 3.0;          // plant pole (rad/s)
  bool pi = false;         // PI feedback (kP, kI) instead of a gain k
  double k = 2.5;          // gain (or kP)
  double ki = 20.0;        // kI when pi
  bool delay = false;      // a unit delay before the plant input
  double wn_hz = 1.0;      // command filter natural frequency (Hz)
  double zeta = 1.0;       // and damping (1: a defective double pole)
  double ff_a = 0.5, ff_b = 0.3, ff_c = 0.2;
  bool ff_on_ref = false;  // feed forward the filtered command instead of its rate
  double g = 1.0;          // yy = g * ref, the "exact" loop's controlled variable
  bool pre_gain = false;   // a tuned gain "pre" (k = pre_k) between cmd and the filter
  double pre_k = 1.5;
};

// cmd --cf--> ref, rate;  e = ref - y;  u_fb = k e (or PI);  u_ff = ff(rate or ref);
// u_c = u_fb + u_ff (--delay-->) u;  plant a/(s+a): u -> y;  yy = g ref.
// Loops: "axis" (controlled y) and "exact" (controlled yy), both commanded by cmd.
inline Architecture small_loop(const SmallLoopOptions& o = {}) {
  Diagram d;
  d.sample_time = kSmallTs;
  d.inputs = {"cmd", "aw0"};
  d.plant_inputs = {"u"};
  d.plant_outputs = {"y"};
  d.analysis_points = {"u"};
  if (o.pre_gain) {
    d.blocks.push_back(block_instance("gain", "pre", {"cmd"}, {"cmd_g"}, {parameter("k", o.pre_k)}));
  }
  d.blocks.push_back(block_instance("command_filter", "cf", {o.pre_gain ? "cmd_g" : "cmd"},
                                   {"ref", "rate"},
                                   {parameter("wn", o.wn_hz, false), parameter("zeta", o.zeta, false)}));
  d.blocks.push_back(block_instance("sum", "err", {"ref", "y"}, {"e"}, {}, {1, -1}));
  if (o.pi) {
    d.blocks.push_back(block_instance("pi", "c", {"e", "aw0"}, {"u_fb"},
                                     {parameter("kP", o.k), parameter("kI", o.ki)}));
  } else {
    d.blocks.push_back(block_instance("gain", "c", {"e"}, {"u_fb"}, {parameter("k", o.k)}));
  }
  const std::string ff_in = o.ff_on_ref ? "ref" : "rate";
  d.blocks.push_back(block_instance("feedforward", "ff", {ff_in}, {"u_ff"},
                                   {parameter("a", o.ff_a), parameter("b", o.ff_b), parameter("c", o.ff_c)}));
  d.blocks.push_back(block_instance("sum", "usum", {"u_fb", "u_ff"}, {o.delay ? "u_c" : "u"}, {},
                                   {1, 1}));
  if (o.delay) d.blocks.push_back(block_instance("delay", "dly", {"u_c"}, {"u"}));
  d.blocks.push_back(block_instance("gain", "exact", {"ref"}, {"yy"}, {parameter("k", o.g)}));
  AxisSpec axis;
  axis.name = "axis";
  axis.command = "cmd";
  axis.controlled = "y";
  axis.reference = "ref";
  axis.actuator = "u";
  axis.feedforward_output = "u_ff";
  axis.feedforward_input = ff_in;
  axis.command_filter = "cf";
  AxisSpec exact = axis;
  exact.name = "exact";
  exact.controlled = "yy";
  d.axes = {axis, exact};
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(plant_block(first_order(o.a), kSmallTs));
  return Architecture(std::move(d), std::move(plants), {"first-order"});
}

// Stabilising gains of the reference architecture (all three models), then
// a random relative perturbation of up to `spread` and random feedforward
// filters; `seed` picks the point.
inline void set_reference_point(Architecture& arch, unsigned seed, double spread = 0.3) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto set = [&](const std::string& name, double v) {
    arch.set_parameter(arch.parameter_index(name), v);
  };
  for (const std::string ax : {"roll", "pitch", "yaw"}) {
    set(ax + ".kP", 1.0 * (1.0 + spread * u(rng)));
    set(ax + ".kI", 0.3 * (1.0 + spread * u(rng)));
    set(ax + ".kD", 0.1 * (1.0 + spread * u(rng)));
  }
  set("heave.kP", 0.5 * (1.0 + spread * u(rng)));
  set("heave.kI", 0.3 * (1.0 + spread * u(rng)));
  for (const std::string ax : {"roll", "pitch", "yaw", "heave"}) {
    set(ax + ".a", 0.2 + 0.5 * u(rng));
    set(ax + ".b", 0.4 + 0.3 * u(rng));  // away from 0, where the FF pole s = ln(b)/Ts is steep
    set(ax + ".c", 0.25 + 0.2 * u(rng));
  }
}

// Evaluates `goals` with gradients, then every tunable parameter at +-h
// (h = step * max(1, |x|)), and checks each active piece's gradient against
// the central difference: max_j |g_j - fd_j| <= tol * max(max_j |fd_j|, floor).
// With `fourth_order`, also at +-2h, and the difference is the fourth-order
// one, (8 (f(h) - f(-h)) - (f(2h) - f(-2h))) / (12 h): for values whose
// rounding noise is large (eigenvalues of a loop with clustered poles), a
// step large enough to drown the noise then still has a small truncation error.
inline void expect_gradients_match_fd(Architecture& arch, GoalContext& context,
                                      const std::vector<const Goal*>& goals, double tol = 1e-5,
                                      double step = 1e-6, double floor = 1e-5,
                                      bool fourth_order = false) {
  const std::vector<int>& tunables = context.tunables();
  const int np = static_cast<int>(tunables.size());
  std::vector<std::vector<GoalValue>> base(goals.size());
  context.prepare();
  for (std::size_t g = 0; g < goals.size(); ++g) goals[g]->evaluate(context, true, base[g]);
  // fd[g][model][piece] = gradient by central differences.
  std::vector<std::vector<std::vector<Eigen::VectorXd>>> fd(goals.size());
  std::vector<std::vector<std::vector<bool>>> usable(goals.size());
  for (std::size_t g = 0; g < goals.size(); ++g) {
    fd[g].resize(base[g].size());
    usable[g].resize(base[g].size());
    for (std::size_t m = 0; m < base[g].size(); ++m) {
      fd[g][m].assign(base[g][m].pieces.size(), Eigen::VectorXd::Zero(np));
      usable[g][m].resize(base[g][m].pieces.size());
      for (std::size_t p = 0; p < base[g][m].pieces.size(); ++p) {
        usable[g][m][p] = base[g][m].pieces[p].active;
      }
    }
  }
  std::vector<std::vector<GoalValue>> plus(goals.size()), minus(goals.size());
  std::vector<std::vector<GoalValue>> plus2(goals.size()), minus2(goals.size());
  const auto evaluate_at = [&](int index, double x, std::vector<std::vector<GoalValue>>& out) {
    arch.set_parameter(index, x);
    context.prepare();
    for (std::size_t g = 0; g < goals.size(); ++g) goals[g]->evaluate(context, false, out[g]);
  };
  for (int j = 0; j < np; ++j) {
    const int index = tunables[j];
    const double x0 = arch.parameter(index).value;
    const double h = step * std::max(1.0, std::abs(x0));
    evaluate_at(index, x0 + h, plus);
    evaluate_at(index, x0 - h, minus);
    if (fourth_order) {
      evaluate_at(index, x0 + 2 * h, plus2);
      evaluate_at(index, x0 - 2 * h, minus2);
    }
    for (std::size_t g = 0; g < goals.size(); ++g) {
      for (std::size_t m = 0; m < base[g].size(); ++m) {
        for (std::size_t p = 0; p < base[g][m].pieces.size(); ++p) {
          const GoalPiece& a = plus[g][m].pieces[p];
          const GoalPiece& b = minus[g][m].pieces[p];
          if (!a.active || !b.active) {
            usable[g][m][p] = false;
            continue;
          }
          if (!fourth_order) {
            fd[g][m][p](j) = (a.value - b.value) / (2 * h);
            continue;
          }
          const GoalPiece& a2 = plus2[g][m].pieces[p];
          const GoalPiece& b2 = minus2[g][m].pieces[p];
          if (!a2.active || !b2.active) {
            usable[g][m][p] = false;
            continue;
          }
          fd[g][m][p](j) = (8.0 * (a.value - b.value) - (a2.value - b2.value)) / (12.0 * h);
        }
      }
    }
    arch.set_parameter(index, x0);
  }
  context.prepare();
  int checked = 0;
  for (std::size_t g = 0; g < goals.size(); ++g) {
    for (std::size_t m = 0; m < base[g].size(); ++m) {
      for (std::size_t p = 0; p < base[g][m].pieces.size(); ++p) {
        if (!usable[g][m][p]) continue;
        const Eigen::VectorXd& analytic = base[g][m].pieces[p].gradient;
        const Eigen::VectorXd& numeric = fd[g][m][p];
        const double scale = std::max(numeric.cwiseAbs().maxCoeff(), floor);
        const double err = (analytic - numeric).cwiseAbs().maxCoeff();
        ++checked;
        EXPECT_LE(err, tol * scale)
            << goals[g]->name() << " model " << base[g][m].model << " piece " << p
            << " value " << base[g][m].pieces[p].value << "\n analytic " << analytic.transpose()
            << "\n numeric  " << numeric.transpose();
      }
    }
  }
  EXPECT_GT(checked, 0);
}

}  // namespace aerotune::testing
