// The optimiser with the real goals and GoalContext on a problem whose
// optimum is known in closed form: a first-order plant under PI control,
// step tracking against a reference model that *is* the closed loop at
// known gains k* (built in the same diagram from fixed blocks). The
// tracking gap is 0 exactly at k* (the closed-loop transfer function
// determines kP and kI), so the best PI gains are k*.
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/goals/goal_factory.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune.hpp"
#include "support/diagram_builders.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

constexpr double kTs = 0.01;
constexpr double kPole = 2.0;   // plant a / (s + a), a in rad/s
constexpr double kPStar = 1.5;  // the reference loop's gains
constexpr double kIStar = 1.0;  // 1/s

using testing::fixed;
using testing::tunable;

using testing::block_instance;  // at Ts = 0.01 s, kTs

// r -> (+) e -> PI(kP, kI) -> u -> plant -> y, e = r - y; and, open loop
// (the frequency evaluation allows no loop that bypasses the plant), the
// reference yr = T*(z) r, T* the closed loop at k*:
//   G = g / (z - p), g = 1 - p (ZOH of a / (s + a)),
//   C = (kP z - (kP - kI Ts)) / (z - 1),
//   T = C G / (1 + C G) = g kP (z - z0) / ((z - r1)(z - r2)),
//   z0 = (kP - kI Ts) / kP, r1 r2 = p + g (kI Ts - kP), r1 + r2 = 1 + p - g kP,
// realised as FF(a = z0, b = r1, c = g kP), z^-1, FF(a = 0, b = r2, c = 1).
// k* is chosen with real closed-loop poles (s^2 + 5 s + 2 in continuous time).
Architecture pi_architecture(double kp0, double ki0) {
  Diagram d;
  d.sample_time = kTs;
  d.inputs = {"r"};
  d.plant_inputs = {"u"};
  d.plant_outputs = {"y"};
  d.analysis_points = {"u"};
  const double p = std::exp(-kPole * kTs);
  const double g = 1.0 - p;
  const double z0 = (kPStar - kIStar * kTs) / kPStar;
  const double sum = 1.0 + p - g * kPStar;
  const double product = p + g * (kIStar * kTs - kPStar);
  const double root = std::sqrt(sum * sum - 4.0 * product);
  const double r1 = 0.5 * (sum + root);
  const double r2 = 0.5 * (sum - root);
  d.blocks.push_back(block_instance("sum", "err", {"r", "y"}, {"e"}, {}, {1, -1}));
  d.blocks.push_back(block_instance("pi", "pi", {"e", "e"}, {"u"},
                           {tunable("kP", kp0, 0.0, 10.0), tunable("kI", ki0, 0.0, 20.0),
                            fixed("kaw", 0.0)}));
  d.blocks.push_back(block_instance("feedforward", "ref1", {"r"}, {"ref_a"},
                           {fixed("a", z0), fixed("b", r1), fixed("c", g * kPStar)}));
  d.blocks.push_back(block_instance("delay", "ref_delay", {"ref_a"}, {"ref_b"}));
  d.blocks.push_back(block_instance("feedforward", "ref2", {"ref_b"}, {"yr"},
                           {fixed("a", 0.0), fixed("b", r2), fixed("c", 1.0)}));
  AxisSpec loop;
  loop.name = "y";
  loop.command = "r";
  loop.controlled = "y";
  loop.reference = "yr";
  loop.actuator = "u";
  d.axes = {loop};

  BlockSpec plant;
  plant.type = "plant";
  plant.name = "plant";
  plant.sample_time = kTs;
  plant.model = StateSpace(Eigen::MatrixXd::Constant(1, 1, -kPole),
                           Eigen::MatrixXd::Constant(1, 1, kPole), Eigen::MatrixXd::Constant(1, 1, 1.0),
                           Eigen::MatrixXd::Zero(1, 1), 0.0, {{"x", ""}}, {{"u", ""}}, {{"y", ""}});
  std::vector<std::unique_ptr<Block>> plants;
  plants.push_back(make_block(plant));
  return Architecture(std::move(d), std::move(plants), {"first-order"});
}

std::vector<std::unique_ptr<Goal>> pi_goals(const Architecture& arch) {
  std::vector<std::unique_ptr<Goal>> goals;
  StepTrackingGoalConfig tracking;
  tracking.common.name = "tracking";
  tracking.horizon_s = 3.0;
  goals.push_back(make_goal(tracking, arch));
  goals.push_back(make_goal(StabilityGoalConfig{}, arch));
  return goals;
}

struct Case {
  const char* name;
  TuneBackend backend;
  double gain_tol;
};

class TuneFirstOrderPi : public ::testing::TestWithParam<Case> {};

TEST_P(TuneFirstOrderPi, FindsTheReferenceGainsFromSeveralStarts) {
  const Architecture arch = pi_architecture(0.5, 1.0);
  const auto goals = pi_goals(arch);
  TuneOptions options;
  options.backend = GetParam().backend;
  // Ipopt needs many more iterations at the optimum, where the tracking gap
  // (a norm) has its apex: two starts keep the test quick.
  options.starts = GetParam().backend == TuneBackend::kIpopt ? 2 : 3;
  options.seed = 11;
  options.threads = 2;
  // The optimum is a zero gap: the relative stall test would stop within
  // 1e-9 of it, before the gains settle to 1e-3; this test is about the
  // solvers reaching the optimum itself.
  options.soft_tolerance = 0.0;
  const TuneResult r = tune(arch, goals, options);
  const std::vector<int> tunables = arch.tunable_parameters();
  ASSERT_EQ(tunables.size(), 2u);
  EXPECT_EQ(arch.parameter_ref(tunables[0]).name, "pi.kP");
  for (const StartSummary& s : r.summary.starts) {
    SCOPED_TRACE(::testing::Message() << "start " << s.index << " from (" << s.start_values[0]
                                      << ", " << s.start_values[1] << "): "
                                      << to_string(s.termination) << " " << s.message);
    EXPECT_NEAR(s.best_values[0], kPStar, GetParam().gain_tol);
    EXPECT_NEAR(s.best_values[1], kIStar, GetParam().gain_tol);
    EXPECT_TRUE(s.feasible);
  }
  EXPECT_LT(r.summary.soft, 1e-3);
  EXPECT_TRUE(r.summary.feasible);
  ASSERT_EQ(r.summary.goals.size(), 2u);
  EXPECT_EQ(r.summary.goals[0].name, "tracking");
  EXPECT_EQ(r.summary.goals[0].model_name, "first-order");
  EXPECT_FALSE(r.summary.goals[0].hard);
  EXPECT_TRUE(r.summary.goals[1].hard);
}

INSTANTIATE_TEST_SUITE_P(Backends, TuneFirstOrderPi,
                         ::testing::Values(Case{"nlopt", TuneBackend::kNlopt, 1e-3},
                                           Case{"ipopt", TuneBackend::kIpopt, 1e-3}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.name);
                         });

TEST(TuneGoals, DefaultEvaluatorAgreesWithTheGoalsDirectly) {
  // The tuner's reported value of each goal is the goal's own value at the
  // tuned parameters, evaluated independently on a fresh context.
  const Architecture arch = pi_architecture(0.5, 1.0);
  const auto goals = pi_goals(arch);
  TuneOptions options;
  options.starts = 1;
  const TuneResult r = tune(arch, goals, options);
  Architecture tuned = arch;
  tuned.set_parameter_values(r.parameters);
  GoalContext context(tuned);
  context.prepare();
  for (std::size_t g = 0; g < goals.size(); ++g) {
    std::vector<GoalValue> values;
    goals[g]->evaluate(context, false, values);
    ASSERT_EQ(values.size(), 1u);
    EXPECT_EQ(values[0].value, r.summary.goals[g].value) << goals[g]->name();
  }
}

// The default evaluator keeps its context's caches when asked for the same
// point again (SLSQP asks for the gradient where its line search has just
// evaluated without one): the values and gradients must be those of a
// fresh evaluator, bit for bit, on the reference spec's goals (every kind).
TEST(TuneGoals, SamePointAgainMatchesAFreshEvaluator) {
  const TuningSpec& spec = testing::reference_spec();
  const Architecture arch = build_architecture(spec);
  const auto owned = make_spec_goals(spec, arch);
  std::vector<const Goal*> goals;
  for (const auto& g : owned) goals.push_back(g.get());
  const std::vector<int> tunables = arch.tunable_parameters();
  Eigen::VectorXd x0(static_cast<Eigen::Index>(tunables.size()));
  for (std::size_t i = 0; i < tunables.size(); ++i) {
    x0[static_cast<Eigen::Index>(i)] = arch.parameter(tunables[i]).value;
  }
  const Eigen::VectorXd x1 = x0 * 1.02;
  auto reused = make_goal_evaluator(arch, goals, spec.goal_context);
  auto fresh = make_goal_evaluator(arch, goals, spec.goal_context);
  std::vector<std::vector<GoalValue>> got, want, scratch;
  reused->evaluate(x0, true, scratch);
  reused->evaluate(x1, false, scratch);
  reused->evaluate(x1, true, got);
  fresh->evaluate(x1, true, want);
  ASSERT_EQ(got.size(), want.size());
  int gradients = 0;
  for (std::size_t g = 0; g < got.size(); ++g) {
    ASSERT_EQ(got[g].size(), want[g].size());
    for (std::size_t m = 0; m < got[g].size(); ++m) {
      SCOPED_TRACE(::testing::Message() << goals[g]->name() << " model " << m);
      EXPECT_EQ(got[g][m].value, want[g][m].value);
      ASSERT_EQ(got[g][m].pieces.size(), want[g][m].pieces.size());
      for (std::size_t p = 0; p < got[g][m].pieces.size(); ++p) {
        const GoalPiece& a = got[g][m].pieces[p];
        const GoalPiece& b = want[g][m].pieces[p];
        EXPECT_EQ(a.active, b.active);
        if (!b.active) continue;
        EXPECT_EQ(a.value, b.value);
        EXPECT_EQ(a.gradient, b.gradient);
        gradients += b.gradient.size() > 0 && b.gradient.norm() > 0.0 ? 1 : 0;
      }
    }
  }
  EXPECT_GT(gradients, 20);
  // A value-only evaluation after the gradient one, at the same point: the same values.
  reused->evaluate(x1, false, got);
  for (std::size_t g = 0; g < got.size(); ++g) {
    for (std::size_t m = 0; m < got[g].size(); ++m) EXPECT_EQ(got[g][m].value, want[g][m].value);
  }
}

}  // namespace
}  // namespace aerotune
