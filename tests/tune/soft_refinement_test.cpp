// The second phase on the reference problem: after the tune, the soft
// pieces other than the worst come down while the worst stays within the
// soft tolerance and every hard goal stays met.
#include "aerotune/tune/soft_refinement.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

struct PieceValues {
  std::vector<double> soft;
  double hard = -1.0;
};

PieceValues pieces_at(const Architecture& arch, const std::vector<const Goal*>& goals,
                      const TuningSpec& spec, const Eigen::VectorXd& x) {
  auto evaluator = make_goal_evaluator(arch, goals, spec.goal_context);
  std::vector<std::vector<GoalValue>> out;
  evaluator->evaluate(x, false, out);
  PieceValues p;
  for (std::size_t g = 0; g < goals.size(); ++g) {
    for (const GoalValue& v : out[g]) {
      for (const GoalPiece& piece : v.pieces) {
        if (!piece.active) continue;
        if (goals[g]->hard()) {
          p.hard = std::max(p.hard, piece.value);
        } else {
          p.soft.push_back(piece.value);
        }
      }
    }
  }
  return p;
}

TEST(SoftRefinement, LowersANonWorstSoftPieceWithoutRaisingTheWorst) {
  const TuningSpec& spec = testing::reference_spec();
  const Architecture arch = build_architecture(spec);
  const auto owned = make_spec_goals(spec, arch);
  std::vector<const Goal*> goals;
  for (const auto& g : owned) goals.push_back(g.get());
  TuneOptions options = spec.tuning;
  options.starts = 1;
  options.threads = 1;
  const TuneResult tuned = tune(arch, goals, options, spec.goal_context);
  ASSERT_TRUE(tuned.summary.feasible);

  SoftRefinementOptions refine;
  refine.soft_tolerance = options.soft_tolerance;
  const SoftRefinementResult r =
      refine_soft_goals(arch, goals, tuned.tunable_values, options, refine, spec.goal_context);
  ASSERT_TRUE(r.improved);

  const PieceValues before = pieces_at(arch, goals, spec, tuned.tunable_values);
  const PieceValues after = pieces_at(arch, goals, spec, r.tunable_values);
  ASSERT_EQ(before.soft.size(), after.soft.size());
  ASSERT_GE(before.soft.size(), 4u);  // one tracking piece per axis and model
  const double worst_before = *std::max_element(before.soft.begin(), before.soft.end());
  const double worst_after = *std::max_element(after.soft.begin(), after.soft.end());
  EXPECT_EQ(worst_before, r.worst_before);
  EXPECT_EQ(worst_after, r.worst_after);
  // The worst is held (within the soft tolerance) ...
  EXPECT_LE(worst_after, worst_before * (1.0 + refine.soft_tolerance));
  // ... and a piece that was not the worst comes down by more than 5 %.
  double largest_drop = 0.0;
  for (std::size_t i = 0; i < before.soft.size(); ++i) {
    if (before.soft[i] >= worst_before) continue;
    largest_drop = std::max(largest_drop, (before.soft[i] - after.soft[i]) / before.soft[i]);
  }
  EXPECT_GT(largest_drop, 0.05);
  double sum_before = 0.0, sum_after = 0.0;
  for (std::size_t i = 0; i < before.soft.size(); ++i) {
    sum_before += before.soft[i];
    sum_after += after.soft[i];
  }
  EXPECT_DOUBLE_EQ(sum_before, r.sum_before);
  EXPECT_LT(sum_after, sum_before);
  // Every hard goal still met.
  EXPECT_LE(after.hard, 1.0 + options.feasibility_tolerance);
  EXPECT_GT(r.evaluations, 2);
}

}  // namespace
}  // namespace aerotune
