// What a Monte Carlo sample must equal: the ordinary analysis of the spec
// on that sample's model alone, as `analyze` computes it.
#pragma once

#include <gtest/gtest.h>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/uncertainty/monte_carlo.hpp"

namespace aerotune::testing {

// Expects `sample`'s goal values to be, bit for bit, evaluate_spec_goals'
// on `one` (the spec on the sample's model alone) at `gains`, and returns
// analyze_architecture's analysis there, for the margins and steps.
inline ArchitectureAnalysis expect_goals_of_standalone_analysis(const TuningSpec& one,
                                                                const Eigen::VectorXd& gains,
                                                                const MonteCarloSample& sample) {
  Architecture arch = build_architecture(one);
  arch.set_parameter_values(gains);
  const auto goals = make_spec_goals(one, arch);
  const GoalEvaluation e = evaluate_spec_goals(one, arch, goals);
  EXPECT_EQ(e.goals.size(), sample.goal_values.size());
  for (std::size_t g = 0; g < e.goals.size() && g < sample.goal_values.size(); ++g) {
    EXPECT_EQ(sample.goal_values[g], e.goals[g].value) << e.goals[g].name;  // bit for bit
  }
  return analyze_architecture(arch, analysis_options(one));
}

}  // namespace aerotune::testing
