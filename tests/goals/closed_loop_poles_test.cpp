// The closed-loop poles from the loop's small determinant
// (lti/loop_poles.hpp) against the dense QR iteration on the closed loop:
// on the reference problem (its loops forced through the structured path),
// and on a 300-state plant, where the goal context takes that path itself:
// the same goal values to 1e-10, and the same gradients.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/lti/loop_poles.hpp"
#include "aerotune/lti/simulate.hpp"
#include "aerotune/lti/step_metrics.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "goals/goal_test_helpers.hpp"
#include "support/reference_problem.hpp"
#include "support/structural_modes.hpp"

namespace aerotune {
namespace {

// Each dense eigenvalue matched to the nearest unused one of `values`:
// within 1e-10 max(1, |z|), or 1e-6 inside a cluster (another eigenvalue
// within 1e-5: a double pole, which neither path resolves beyond ~sqrt(eps)).
void expect_same_poles(const Eigen::VectorXcd& values, const Eigen::MatrixXd& a) {
  const Eigen::VectorXcd dense = Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues();
  ASSERT_EQ(values.size(), dense.size());
  std::vector<char> used(values.size(), 0);
  for (Eigen::Index i = 0; i < dense.size(); ++i) {
    double nearest_other = INFINITY;
    for (Eigen::Index j = 0; j < dense.size(); ++j) {
      if (j != i) nearest_other = std::min(nearest_other, std::abs(dense(j) - dense(i)));
    }
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < values.size(); ++j) {
      if (used[j]) continue;
      if (best < 0 || std::abs(values(j) - dense(i)) < std::abs(values(best) - dense(i))) best = j;
    }
    ASSERT_GE(best, 0);
    used[best] = 1;
    const double tolerance = (nearest_other < 1e-5 ? 1e-6 : 1e-10) * std::max(1.0, std::abs(dense(i)));
    EXPECT_LT(std::abs(values(best) - dense(i)), tolerance) << "dense pole " << dense(i);
  }
}

TEST(ClosedLoopPoles, TheReferenceLoopsBySmallDeterminantMatchTheDensePoles) {
  Architecture arch = testing::reference_architecture();
  testing::set_reference_point(arch, 21);
  for (int m = 0; m < arch.num_models(); ++m) {
    const StateSpace cl = arch.closed_loop(m, {}, {});
    const StateSpace& plant = arch.plant(m).realization();
    LoopPoles poles(plant);
    EXPECT_EQ(poles.num_modal_states(), plant.num_states());
    ASSERT_TRUE(poles.set_loop(cl.a(), cl.num_states() - plant.num_states())) << m;
    EXPECT_FALSE(poles.outside_states().empty());  // the command and feedforward filters
    Eigen::VectorXcd values;
    ASSERT_TRUE(poles.eigenvalues(values)) << m;
    expect_same_poles(values, cl.a());
  }
}

struct LargeProblem {
  TuningSpec spec = testing::spec_with_states(testing::reference_spec(), 300);
  Architecture arch = build_architecture(spec);
  std::vector<std::unique_ptr<Goal>> goals = make_spec_goals(spec, arch);
};

const LargeProblem& large() {
  static const LargeProblem p;
  return p;
}

std::vector<std::vector<GoalValue>> evaluate_all(const LargeProblem& p, bool structured) {
  GoalContextOptions options = p.spec.goal_context;
  options.structured_poles = structured;
  GoalContext context(p.arch, options);
  context.prepare();
  std::vector<std::vector<GoalValue>> values(p.goals.size());
  for (std::size_t g = 0; g < p.goals.size(); ++g) p.goals[g]->evaluate(context, true, values[g]);
  return values;
}

TEST(ClosedLoopPoles, A300StatePlantTakesTheStructuredPathWithTheDensePoles) {
  const LargeProblem& p = large();
  for (int m = 0; m < p.arch.num_models(); ++m) {
    ASSERT_EQ(p.arch.plant(m).num_states(), 300);
    GoalContext context(p.arch, p.spec.goal_context);
    context.prepare();
    const ClosedLoopModel& loop = context.closed_loop(m, false);
    expect_same_poles(context.eigen(m).values, loop.system.a());
  }
}

// sigma_min(zI - A) by inverse iteration: how far z is from being an
// eigenvalue of A (its backward error).
double distance_to_eigenvalue(const Eigen::MatrixXd& a, std::complex<double> z) {
  Eigen::MatrixXcd m = -a.cast<std::complex<double>>();
  m.diagonal().array() += z;
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(m);
  Eigen::VectorXcd x = Eigen::VectorXcd::Ones(a.rows()) / std::sqrt(static_cast<double>(a.rows()));
  double sigma = INFINITY;
  for (int it = 0; it < 4; ++it) {
    const Eigen::VectorXcd y = lu.solve(x);
    sigma = 1.0 / y.norm();
    x = y * sigma;
  }
  return sigma;
}

// The lightly damped poles nearest the unit circle are ill-conditioned:
// the dense QR iteration on the 330-state loop leaves them ~1e-12 off
// (backward error ~eps |A| times their condition), which the decay measure
// s = ln(z) / Ts amplifies to ~1e-10 in a stability value. The poles from
// the small determinant are at least as accurate, by their distance to
// being an eigenvalue of the closed loop.
TEST(ClosedLoopPoles, A300StatePlantsSlowestPolesAreAtLeastAsAccurateAsTheDenseOnes) {
  const LargeProblem& p = large();
  GoalContext context(p.arch, p.spec.goal_context);
  context.prepare();
  const Eigen::MatrixXd& a = context.closed_loop(0, false).system.a();
  const Eigen::VectorXcd structured = context.eigen(0).values;
  const Eigen::VectorXcd dense = Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues();
  std::vector<Eigen::Index> order(dense.size());
  for (Eigen::Index i = 0; i < dense.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](Eigen::Index x, Eigen::Index y) { return std::abs(dense(x)) > std::abs(dense(y)); });
  for (int q = 0; q < 6; ++q) {
    const std::complex<double> zd = dense(order[q]);
    Eigen::Index best = 0;
    for (Eigen::Index j = 0; j < structured.size(); ++j) {
      if (std::abs(structured(j) - zd) < std::abs(structured(best) - zd)) best = j;
    }
    EXPECT_LT(std::abs(structured(best) - zd), 1e-10);
    EXPECT_LE(distance_to_eigenvalue(a, structured(best)), 2.0 * distance_to_eigenvalue(a, zd) + 1e-17)
        << zd;
  }
}

// Every goal value as the dense path gives it: to 1e-10, the pole-based
// ones to the dense path's own accuracy there (1e-8, above); gradients to
// 1e-7 of their size.
TEST(ClosedLoopPoles, A300StatePlantGivesTheDenseGoalValuesAndGradients) {
  const LargeProblem& p = large();
  const auto structured = evaluate_all(p, true);
  const auto dense = evaluate_all(p, false);
  int pole_pieces = 0;
  for (std::size_t g = 0; g < p.goals.size(); ++g) {
    ASSERT_EQ(structured[g].size(), dense[g].size());
    for (std::size_t v = 0; v < dense[g].size(); ++v) {
      const GoalValue& s = structured[g][v];
      const GoalValue& d = dense[g][v];
      const std::string what = p.goals[g]->name() + " model " + std::to_string(d.model);
      const bool of_poles = p.goals[g]->kind() == "stability" || p.goals[g]->kind() == "poles";
      const double tolerance = of_poles ? 1e-8 : 1e-10;
      if (std::isfinite(d.value)) {
        EXPECT_NEAR(s.value, d.value, tolerance * std::max(1.0, std::abs(d.value))) << what;
      } else {
        EXPECT_EQ(s.value, d.value) << what;
      }
      ASSERT_EQ(s.pieces.size(), d.pieces.size());
      for (std::size_t k = 0; k < d.pieces.size(); ++k) {
        if (!d.pieces[k].active || !std::isfinite(d.pieces[k].value)) continue;
        if (of_poles) ++pole_pieces;
        EXPECT_NEAR(s.pieces[k].value, d.pieces[k].value, tolerance * std::max(1.0, std::abs(d.pieces[k].value)))
            << what << " piece " << k;
        const double scale = std::max(1.0, d.pieces[k].gradient.norm());
        EXPECT_LT((s.pieces[k].gradient - d.pieces[k].gradient).norm(), 1e-7 * scale) << what << " piece " << k;
      }
    }
  }
  EXPECT_GT(pole_pieces, 0);
}

TEST(ClosedLoopPoles, TheAnalysisOfA300StatePlantHasTheDensePoles) {
  const LargeProblem& p = large();
  AnalysisOptions options;
  options.grid_rad_s = frequency_grid_rad_s(p.spec);
  const ArchitectureAnalysis a = analyze_architecture(p.arch, options);
  for (const ModelAnalysis& m : a.models) {
    const StateSpace cl = p.arch.closed_loop(m.model, {}, {});
    Eigen::VectorXcd values(static_cast<Eigen::Index>(m.poles.size()));
    for (std::size_t i = 0; i < m.poles.size(); ++i) values(static_cast<Eigen::Index>(i)) = m.poles[i].value;
    expect_same_poles(values, cl.a());
    EXPECT_DOUBLE_EQ(m.spectral_radius, spectral_radius(m.poles));
  }
  // The command steps, simulated in the loop's reduced form, against the
  // dense simulation of the same closed loop.
  const int steps = static_cast<int>(std::llround(options.step_horizon_s / p.arch.sample_time())) + 1;
  int compared = 0;
  for (const StepAnalysis& s : a.steps) {
    if (!s.valid) continue;
    const AxisSpec* axis = nullptr;
    for (const AxisSpec& x : p.arch.diagram().axes) {
      if (x.name == s.axis) axis = &x;
    }
    ASSERT_NE(axis, nullptr);
    const StateSpace cl = p.arch.closed_loop(s.model, {axis->command}, {axis->controlled, axis->actuator});
    const SimulationResult r = simulate(cl, Eigen::MatrixXd::Constant(steps, 1, options.step_size));
    const StepMetrics dense = step_metrics(r.t, r.y.col(0), r.y.col(1), options.step_size);
    const auto near = [](double x, double y) {
      return (std::isinf(x) && x == y) || std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(y));
    };
    EXPECT_TRUE(near(s.metrics.t90_s, dense.t90_s)) << s.axis << " " << s.metrics.t90_s << " " << dense.t90_s;
    EXPECT_TRUE(near(s.metrics.overshoot_pct, dense.overshoot_pct)) << s.axis;
    EXPECT_TRUE(near(s.metrics.settling_time_s, dense.settling_time_s)) << s.axis;
    EXPECT_TRUE(near(s.metrics.peak_actuator, dense.peak_actuator)) << s.axis;
    ++compared;
  }
  EXPECT_GT(compared, 0);
}

}  // namespace
}  // namespace aerotune
