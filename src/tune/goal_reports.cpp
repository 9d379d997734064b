// The per-goal, per-model report of one evaluation (tune's final analysis,
// and `analyze` of a gains file).
#include <algorithm>

#include "aerotune/tune/tune.hpp"

namespace aerotune {

GoalEvaluation evaluate_goal_reports(const Architecture& architecture,
                                     const std::vector<const Goal*>& goals,
                                     GoalEvaluator& evaluator,
                                     const Eigen::VectorXd& tunable_values,
                                     double feasibility_tolerance) {
  std::vector<std::vector<GoalValue>> values(goals.size());
  evaluator.evaluate(tunable_values, false, values);
  GoalEvaluation result;
  for (std::size_t g = 0; g < goals.size(); ++g) {
    const Goal& goal = *goals[g];
    for (std::size_t s = 0; s < values[g].size() && s < goal.models().size(); ++s) {
      const GoalValue& v = values[g][s];
      GoalReport report;
      report.goal = static_cast<int>(g);
      report.name = goal.name();
      report.kind = goal.kind();
      report.hard = goal.hard();
      report.model = goal.models()[s];
      report.model_name = architecture.model_name(report.model);
      report.value = v.value;
      report.met = v.value <= 1.0 + feasibility_tolerance;
      report.where = v.where;
      report.frequency_hz = v.frequency_hz;
      double& largest = goal.hard() ? result.hard : result.soft;
      largest = std::max(largest, v.value);
      if (goal.hard() &&
          (result.worst_hard < 0 || v.value > result.goals[result.worst_hard].value)) {
        result.worst_hard = static_cast<int>(result.goals.size());
      }
      result.goals.push_back(std::move(report));
    }
  }
  result.feasible = result.worst_hard < 0 || result.hard <= 1.0 + feasibility_tolerance;
  return result;
}

}  // namespace aerotune
