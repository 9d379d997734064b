// The figure builders of design_figures.hpp, one per goal kind (private).
#pragma once

#include <complex>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/goals/goal_factory.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune.hpp"
#include "report/figure.hpp"

namespace aerotune::report_detail {

// Closed-loop transfers between named signals on the spec's grid, every
// model, and exactly at any frequency (for the worst points).
class Channels {
 public:
  // Entry c is the transfer from an injection at pairs[c].first to the
  // measured pairs[c].second.
  Channels(const Architecture& architecture, const std::vector<std::pair<std::string, std::string>>& pairs,
           const std::vector<double>& grid_rad_s);
  // [k] of channel c on model m.
  const std::vector<std::complex<double>>& on_grid(int c, int m) const {
    return grid_[static_cast<std::size_t>(c)][static_cast<std::size_t>(m)];
  }
  std::complex<double> at(int c, int m, double w_rad_s);

 private:
  std::vector<std::pair<int, int>> entries_;  // (output, input) of each channel
  std::unique_ptr<ClosedLoopFrequencyResponse> response_;
  std::vector<std::vector<std::vector<std::complex<double>>>> grid_;  // [channel][model][k]
  std::vector<Eigen::MatrixXcd> scratch_;
  double nyquist_ = 0.0;
};

struct FigureContext {
  const TuningSpec& spec;
  const Architecture& architecture;
  const GoalEvaluation& goals;
  const ArchitectureAnalysis& analysis;
  std::vector<double> grid_rad_s;
  std::vector<double> grid_hz;
  // The sensitivity of every analysis point (channel i: point i to itself).
  std::unique_ptr<Channels> points;

  int point_index(const std::string& point) const;
  // The reports of goal `goal` (index into spec.goals), one per model.
  std::vector<const GoalReport*> reports(int goal) const;
};

// The goal's analysis points (every analysis point when `points` is empty).
std::vector<std::string> goal_points(const FigureContext& c, const std::vector<std::string>& points);
// "label" when `where` is "label" or starts with "label at ...".
bool where_names(const std::string& where, const std::string& label);
// "nominal: 0.9999 (met)" for a worst-point label.
std::string value_label(const GoalReport& report);

Json margins_figure(FigureContext& c, int goal, const MarginsGoalConfig& config);
Json sensitivity_figure(FigureContext& c, int goal, const SensitivityGoalConfig& config);
Json gain_figure(FigureContext& c, int goal, const GainGoalConfig& config);
Json step_tracking_figure(FigureContext& c, int goal, const StepTrackingGoalConfig& config);
Json feedforward_figure(FigureContext& c, int goal, const FeedforwardAuthorityGoalConfig& config);
Json poles_figure(FigureContext& c, int goal, const PolesGoalConfig& config);
Json stability_figure(FigureContext& c, int goal, const StabilityGoalConfig& config);
// Any other goal kind: its value on each model against the bound.
Json value_figure(FigureContext& c, int goal, const GoalCommon& common, const std::string& kind);
Json loop_figure(FigureContext& c, const std::string& point);

}  // namespace aerotune::report_detail
