#include "cli/goal_report.hpp"

#include <fmt/format.h>

#include <cmath>

namespace aerotune::cli {

void add_goals_json(const GoalEvaluation& e, Json& j) {
  Json goals = Json::array();
  for (const GoalReport& g : e.goals) {
    Json notes = Json::array();
    if (!std::isfinite(g.value)) {
      notes.push_back(fmt::format("value: {} ({})", std::isnan(g.value) ? "nan" : "+inf",
                                  g.where.empty() ? "the closed loop could not meet it at any scale"
                                                  : g.where));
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
