// The figure of a goal the report draws no dedicated view of: its value on
// each model against the bound, with where the goal says it is attained.
#include <fmt/format.h>

#include <string>
#include <vector>

#include "aerotune/core/text.hpp"
#include "report/goal_figures.hpp"

namespace aerotune::report_detail {

Json value_figure(FigureContext& c, int goal, const GoalCommon& common, const std::string& kind) {
  Json figure = make_figure(
      fmt::format("goal-{}", goal), common.name.empty() ? kind : common.name, "goals",
      fmt::format("The {} goal's normalised value on each model{}; where each is attained is in "
                  "the notes (docs/goals.md gives its formula).",
                  kind, common.hard ? " against its bound 1" : " (soft: minimised)"),
      1);
  Json panel = make_panel("goal value per model", {"model (index)", false}, {"value", false});
  const std::vector<const GoalReport*> reports = c.reports(goal);
  if (common.hard && !reports.empty()) {
    panel["series"].push_back(make_series("bound", "bound", "bound",
                                          {-0.5, static_cast<double>(reports.size()) - 0.5},
                                          {1.0, 1.0}));
  }
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const GoalReport& r = *reports[i];
    panel["series"].push_back(make_point(r.model_name, r.model_name, "worst",
                                         static_cast<double>(i), r.value, value_label(r)));
    panel["notes"].push_back(fmt::format("{}{}", value_label(r),
                                         r.where.empty() ? "" : " at " + r.where));
  }
  figure["panels"].push_back(std::move(panel));
  return figure;
}

}  // namespace aerotune::report_detail
