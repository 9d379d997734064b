// Worst-case tuning: the search finds the worst point of a box where it is
// known (a vertex, found independently on a grid), and the worst-case
// design meets every hard goal on the whole box where the nominal design
// does not (checked by Monte Carlo, the other code path).
#include "aerotune/uncertainty/worst_case.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/uncertainty/monte_carlo.hpp"
#include "io/io_test_helpers.hpp"

namespace aerotune {
namespace {

using testing::read;
using testing::source;

const std::string kSpec = "tests/fixtures/uncertainty/uncertain-climb-spec.yaml";

TuningSpec worst_case_spec() {
  std::string text = read(source(kSpec));
  const std::string from = "file: uncertain-climb.yaml}";
  text.replace(text.find(from), from.size(), "file: uncertain-climb.yaml, uncertainty: worst-case}");
  return parse_tuning_spec(text, source(kSpec));
}

// The share of `samples` box samples on which every hard goal is met.
double share_meeting_every_hard_goal(const TuningSpec& spec, const Eigen::VectorXd& gains,
                                     int samples) {
  MonteCarloOptions o;
  o.samples = samples;
  o.seed = 2026;
  const MonteCarloResult r = run_monte_carlo(spec, gains, o);
  int met = 0;
  for (const MonteCarloSample& s : r.samples) {
    met += s.worst_hard <= 1.0 + spec.tuning.feasibility_tolerance ? 1 : 0;
  }
  return static_cast<double>(met) / samples;
}

TEST(WorstCase, SearchFindsTheWorstVertex) {
  const TuningSpec spec = worst_case_spec();
  ASSERT_EQ(worst_case_models(spec), (std::vector<int>{0}));
  // A design tuned on the nominal model alone.
  Architecture arch = build_architecture(spec);
  const auto goals = make_spec_goals(spec, arch);
  TuneOptions o = spec.tuning;
  const Eigen::VectorXd gains = tune(arch, goals, o, spec.goal_context).parameters;
  // The worst hard value on an 11 x 11 grid of the box (pole in [1, 3],
  // gain in [1, 4]) is at a vertex.
  const Eigen::VectorXd base = spec.models[0].model.parametric->values();
  double grid_worst = -1.0;
  Eigen::VectorXd grid_at;
  for (int i = 0; i <= 10; ++i) {
    for (int j = 0; j <= 10; ++j) {
      Eigen::VectorXd v = base;
      v[0] = 1.0 + 2.0 * i / 10.0;
      v[1] = 1.0 + 3.0 * j / 10.0;
      const double h = worst_hard_value(spec, 0, v, gains);
      if (h > grid_worst) {
        grid_worst = h;
        grid_at = v;
      }
    }
  }
  ASSERT_TRUE(grid_at[0] == 1.0 || grid_at[0] == 3.0) << grid_at.transpose();
  ASSERT_TRUE(grid_at[1] == 1.0 || grid_at[1] == 4.0) << grid_at.transpose();
  const WorstCasePoint w = search_worst_case(spec, 0, gains, WorstCaseOptions{});
  EXPECT_EQ(w.values[0], grid_at[0]);
  EXPECT_EQ(w.values[1], grid_at[1]);
  EXPECT_GE(w.hard, grid_worst - 1e-12);
  EXPECT_GT(w.hard, 1.0);  // the nominal design does not cover the box
  EXPECT_FALSE(w.goal.empty());
}

TEST(WorstCase, WorstCaseDesignMeetsTheHardGoalsOnTheWholeBox) {
  const TuningSpec spec = worst_case_spec();
  Architecture arch = build_architecture(spec);
  const auto goals = make_spec_goals(spec, arch);
  const Eigen::VectorXd nominal = tune(arch, goals, spec.tuning, spec.goal_context).parameters;
  const double nominal_share = share_meeting_every_hard_goal(spec, nominal, 1000);
  EXPECT_LT(nominal_share, 1.0);

  std::vector<int> rounds_seen;
  const WorstCaseResult w = tune_worst_case(spec, spec.tuning, WorstCaseOptions{},
                                            [&](const WorstCaseRound& r) { rounds_seen.push_back(r.models); });
  EXPECT_TRUE(w.converged);
  ASSERT_GE(w.rounds.size(), 2u);
  EXPECT_EQ(rounds_seen.size(), w.rounds.size());
  EXPECT_EQ(w.rounds[0].models, 1);
  EXPECT_TRUE(w.rounds[0].added);
  EXPECT_GT(w.rounds[0].worst.hard, 1.0);
  EXPECT_FALSE(w.rounds.back().added);
  EXPECT_LE(w.rounds.back().worst.hard, 1.0 + WorstCaseOptions{}.violation_tolerance);
  EXPECT_EQ(w.added.size(), w.rounds.size() - 1);
  EXPECT_EQ(w.added[0].name, "nominal-worst-1");
  EXPECT_TRUE(w.result.summary.feasible);
  EXPECT_EQ(share_meeting_every_hard_goal(spec, w.result.parameters, 1000), 1.0)
      << "nominal-only design: " << nominal_share;
}

}  // namespace
}  // namespace aerotune
