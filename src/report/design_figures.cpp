#include "aerotune/report/design_figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <variant>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/text.hpp"
#include "report/goal_figures.hpp"

namespace aerotune {

namespace report_detail {

namespace {

int index_in(std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it != names.end()) return static_cast<int>(it - names.begin());
  names.push_back(name);
  return static_cast<int>(names.size()) - 1;
}

}  // namespace

Channels::Channels(const Architecture& architecture,
                   const std::vector<std::pair<std::string, std::string>>& pairs,
                   const std::vector<double>& grid_rad_s)
    : nyquist_(kPi / architecture.sample_time()) {
  std::vector<std::string> inputs, outputs;
  for (const auto& [from, to] : pairs) {
    const int i = index_in(inputs, from);
    entries_.emplace_back(index_in(outputs, to), i);
  }
  response_ = std::make_unique<ClosedLoopFrequencyResponse>(architecture, inputs, outputs, grid_rad_s);
  const int models = architecture.num_models();
  grid_.assign(pairs.size(), std::vector<std::vector<std::complex<double>>>(
                                 static_cast<std::size_t>(models),
                                 std::vector<std::complex<double>>(grid_rad_s.size())));
  for (std::size_t k = 0; k < grid_rad_s.size(); ++k) {
    response_->evaluate(static_cast<int>(k), scratch_);
    for (std::size_t c = 0; c < entries_.size(); ++c) {
      for (int m = 0; m < models; ++m) {
        grid_[c][static_cast<std::size_t>(m)][k] =
            scratch_[static_cast<std::size_t>(m)](entries_[c].first, entries_[c].second);
      }
    }
  }
}

std::complex<double> Channels::at(int c, int m, double w_rad_s) {
  response_->evaluate_at(std::min(w_rad_s, nyquist_), scratch_);
  const auto& e = entries_[static_cast<std::size_t>(c)];
  return scratch_[static_cast<std::size_t>(m)](e.first, e.second);
}

int FigureContext::point_index(const std::string& point) const {
  const auto& p = architecture.diagram().analysis_points;
  const auto it = std::find(p.begin(), p.end(), point);
  return it == p.end() ? -1 : static_cast<int>(it - p.begin());
}

std::vector<const GoalReport*> FigureContext::reports(int goal) const {
  std::vector<const GoalReport*> out;
  for (const GoalReport& r : goals.goals) {
    if (r.goal == goal) out.push_back(&r);
  }
  return out;
}

std::vector<std::string> goal_points(const FigureContext& c, const std::vector<std::string>& points) {
  return points.empty() ? c.architecture.diagram().analysis_points : points;
}

bool where_names(const std::string& where, const std::string& label) {
  return where == label || where.rfind(label + " at ", 0) == 0 || where.rfind(label + " in ", 0) == 0 ||
         where.rfind(label + ":", 0) == 0;
}

std::string value_label(const GoalReport& r) {
  return fmt::format("{}: {}{}", r.model_name, short_number(r.value, 4),
                     r.hard ? (r.met ? " (met)" : " (FAILS)") : " (soft)");
}

}  // namespace report_detail

nlohmann::ordered_json design_figures(const TuningSpec& spec, const Architecture& architecture,
                                      const GoalEvaluation& goals,
                                      const ArchitectureAnalysis& analysis) {
  using namespace report_detail;
  FigureContext c{spec, architecture, goals, analysis, frequency_grid_rad_s(spec), {}, nullptr};
  for (double w : c.grid_rad_s) c.grid_hz.push_back(w / kTwoPi);
  std::vector<std::pair<std::string, std::string>> loops;
  for (const std::string& p : architecture.diagram().analysis_points) loops.emplace_back(p, p);
  if (!loops.empty()) c.points = std::make_unique<report_detail::Channels>(architecture, loops, c.grid_rad_s);

  Json figures = Json::array();
  for (std::size_t g = 0; g < spec.goals.size(); ++g) {
    const int goal = static_cast<int>(g);
    figures.push_back(std::visit(
        [&](const auto& config) -> Json {
          using T = std::decay_t<decltype(config)>;
          if constexpr (std::is_same_v<T, MarginsGoalConfig>) return margins_figure(c, goal, config);
          if constexpr (std::is_same_v<T, SensitivityGoalConfig>) return sensitivity_figure(c, goal, config);
          if constexpr (std::is_same_v<T, GainGoalConfig>) return gain_figure(c, goal, config);
          if constexpr (std::is_same_v<T, StepTrackingGoalConfig>) return step_tracking_figure(c, goal, config);
          if constexpr (std::is_same_v<T, FeedforwardAuthorityGoalConfig>) return feedforward_figure(c, goal, config);
          if constexpr (std::is_same_v<T, PolesGoalConfig>) return poles_figure(c, goal, config);
          if constexpr (std::is_same_v<T, StabilityGoalConfig>) return stability_figure(c, goal, config);
          return value_figure(c, goal, config.common, goal_kind(spec.goals[g]));
        },
        spec.goals[g]));
    for (Json& panel : figures.back()["panels"]) merge_coincident_points(panel);
    figures.back()["goal"] = goal;
    figures.back()["kind"] = goal_kind(spec.goals[g]);
  }
  for (const std::string& p : architecture.diagram().analysis_points) figures.push_back(loop_figure(c, p));
  return figures;
}

}  // namespace aerotune
