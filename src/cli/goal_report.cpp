#include "cli/goal_report.hpp"

#include <fmt/format.h>

#include <cmath>

namespace aerotune::cli {

GoalEvaluation evaluate_spec_goals(const TuningSpec& spec, const Architecture& architecture,
                                   const std::vector<std::unique_ptr<Goal>>& goals) {
  std::vector<const Goal*> pointers;
  for (const auto& g : goals) pointers.push_back(g.get());
  std::unique_ptr<GoalEvaluator> evaluator =
      make_goal_evaluator(architecture, pointers, spec.goal_context);
  const std::vector<int> tunables = architecture.tunable_parameters();
  const Eigen::VectorXd all = architecture.parameter_values();
  Eigen::VectorXd x(static_cast<int>(tunables.size()));
  for (std::size_t i = 0; i < tunables.size(); ++i) x[static_cast<int>(i)] = all[tunables[i]];
  return evaluate_goal_reports(architecture, pointers, *evaluator, x,
                               spec.tuning.feasibility_tolerance);
}

void add_goals_json(const GoalEvaluation& e, Json& j) {
  Json goals = Json::array();
  for (const GoalReport& g : e.goals) {
    Json notes = Json::array();
    if (!std::isfinite(g.value)) {
      notes.push_back(fmt::format("value: {} (the closed loop could not meet it at any scale)",
                                  std::isnan(g.value) ? "nan" : "+inf"));
    }
    goals.push_back({{"name", g.name},
                     {"kind", g.kind},
                     {"model", g.model_name},
                     {"hard", g.hard},
                     {"value", number_or_null(g.value)},
                     {"met", g.met},
                     {"where", g.where},
                     {"frequency_hz", number_or_null(g.frequency_hz)},
                     {"notes", notes}});
  }
  j["goals"] = goals;
  j["soft"] = number_or_null(e.soft);
  j["hard"] = number_or_null(e.hard);
  j["feasible"] = e.feasible;
}

std::string goals_table(const GoalEvaluation& e) {
  std::string out = fmt::format("  {:<24} {:<22} {:<12} {:<5} {:>10}  {:<5} {}\n", "goal", "kind",
                                "model", "type", "value", "", "where");
  for (const GoalReport& g : e.goals) {
    out += fmt::format("  {:<24} {:<22} {:<12} {:<5} {:>10}  {:<5} {}\n", g.name, g.kind,
                       g.model_name, g.hard ? "hard" : "soft", short_number(g.value, 4),
                       g.hard ? (g.met ? "pass" : "FAIL") : "", g.where);
  }
  return out;
}

}  // namespace aerotune::cli
