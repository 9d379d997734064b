// The time-domain goal figures: step tracking and feedforward authority,
// from the discrete closed loop's step response (every loop closed, the
// saturation linear, as the goals measure them).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/text.hpp"
#include "aerotune/goals/goal_common.hpp"
#include "aerotune/lti/simulate.hpp"
#include "report/goal_figures.hpp"

namespace aerotune::report_detail {

namespace {

// Samples k = 0..steps of `outputs` after a step of `size` on `input` at
// k = 0, model `model`: one column per output.
std::vector<std::vector<double>> step_of(const Architecture& arch, int model, const std::string& input,
                                         const std::vector<std::string>& outputs, int steps,
                                         double size) {
  const StateSpace cl = arch.closed_loop(model, {input}, outputs);
  const SimulationResult r = simulate(cl, Eigen::MatrixXd::Constant(steps + 1, 1, size));
  std::vector<std::vector<double>> out(outputs.size());
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    const Eigen::VectorXd col = r.y.col(static_cast<Eigen::Index>(o));
    out[o].assign(col.data(), col.data() + col.size());
  }
  return out;
}

std::vector<double> sample_times(int steps, double ts) {
  std::vector<double> t(static_cast<std::size_t>(steps) + 1);
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = static_cast<double>(k) * ts;
  return t;
}

// Index of the largest |y[k] - ref[k]| (ref empty: |y[k]|), finite entries only.
std::size_t largest_deviation(const std::vector<double>& y, const std::vector<double>& ref) {
  std::size_t best = 0;
  double value = -1.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double d = std::abs(y[k] - (ref.empty() ? 0.0 : ref[k]));
    if (std::isfinite(d) && d > value) {
      value = d;
      best = k;
    }
  }
  return best;
}

}  // namespace

Json step_tracking_figure(FigureContext& c, int goal, const StepTrackingGoalConfig& config) {
  const Architecture& arch = c.architecture;
  const std::vector<int> models = resolve_models(config.common, arch);
  const std::vector<int> axes = resolve_axes(
      config.axes, arch, config.common.location,
      [](const AxisSpec& l) { return !l.command.empty() && !l.controlled.empty() && !l.reference.empty(); },
      "command, controlled variable and reference");
  const int steps = static_cast<int>(std::llround(config.horizon_s / arch.sample_time()));
  const std::vector<double> t = sample_times(steps, arch.sample_time());
  Json figure = make_figure(
      fmt::format("goal-{}", goal), config.common.name, "goals",
      fmt::format("Unit step on each axis's command: the controlled variable y against the "
                  "reference y_ref over {} s, the tracking gap shaded; value = ||y - y_ref|| / "
                  "||1 - y_ref|| / {}.",
                  short_number(config.horizon_s, 4), short_number(config.target_gap, 4)),
      2);
  const std::vector<const GoalReport*> reports = c.reports(goal);
  for (int a : axes) {
    const AxisSpec& axis = arch.diagram().axes[static_cast<std::size_t>(a)];
    Json panel = make_panel(fmt::format("{}: {} for a unit step on {}", axis.name, axis.controlled, axis.command),
                            {"time (s)", false}, {axis.controlled, false});
    Json lines = Json::array();
    for (std::size_t mi = 0; mi < models.size(); ++mi) {
      const int m = models[mi];
      const std::string& model = arch.model_name(m);
      const auto r = step_of(arch, m, axis.command, {axis.controlled, axis.reference}, steps, 1.0);
      panel["series"].push_back(between("gap", model, "gap", t, r[1], r[0]));
      lines.push_back(make_series(model, model, "measured", t, r[0]));
      if (mi == 0) lines.push_back(make_series("reference " + axis.reference, "reference", "reference", t, r[1]));
      for (const GoalReport* rep : reports) {
        if (rep->model != m || !where_names(rep->where, axis.name)) continue;
        const std::size_t k = largest_deviation(r[0], r[1]);
        lines.push_back(make_point("worst", model, "worst", t[k], r[0][k], "gap " + value_label(*rep)));
      }
    }
    for (auto& s : lines) panel["series"].push_back(std::move(s));
    figure["panels"].push_back(std::move(panel));
  }
  return figure;
}

Json feedforward_figure(FigureContext& c, int goal, const FeedforwardAuthorityGoalConfig& config) {
  const Architecture& arch = c.architecture;
  const std::vector<int> models = resolve_models(config.common, arch);
  const std::vector<int> axes = resolve_axes(
      config.axes, arch, config.common.location,
      [](const AxisSpec& l) { return !l.command.empty() && !l.feedforward_output.empty(); },
      "command and feedforward output");
  const int steps = static_cast<int>(std::llround(config.horizon_s / arch.sample_time()));
  const std::vector<double> t = sample_times(steps, arch.sample_time());
  const double limit = config.fraction * (config.actuator_upper - config.actuator_lower) / 2.0;
  Json figure = make_figure(
      fmt::format("goal-{}", goal), config.common.name, "goals",
      fmt::format("A step of {} on each axis's command: the feedforward part of the actuator "
                  "command u_ff against |u_ff| <= {} ({} of the half-range), beside the whole "
                  "actuator command (plant input, dotted) and the actuator range [{}, {}].",
                  short_number(config.step_size, 4), short_number(limit, 4),
                  short_number(config.fraction, 4), short_number(config.actuator_lower, 4),
                  short_number(config.actuator_upper, 4)),
      2);
  const std::vector<const GoalReport*> reports = c.reports(goal);
  const std::vector<double> ends = {t.front(), t.back()};
  for (int a : axes) {
    const AxisSpec& axis = arch.diagram().axes[static_cast<std::size_t>(a)];
    Json panel = make_panel(fmt::format("{}: u_ff ({}) and actuator {}", axis.name,
                                        axis.feedforward_output, axis.actuator),
                            {"time (s)", false}, {"controller units", false});
    Json lines = Json::array();
    double edge = std::max({limit, std::abs(config.actuator_lower), std::abs(config.actuator_upper)});
    for (int m : models) {
      const std::string& model = arch.model_name(m);
      std::vector<std::string> outputs = {axis.feedforward_output};
      if (!axis.actuator.empty()) outputs.push_back(axis.actuator);
      const auto r = step_of(arch, m, axis.command, outputs, steps, config.step_size);
      // The view is u_ff's and the actuator range's; the linear actuator
      // command of a large step may leave it (zoom out to see it whole).
      edge = std::max({edge, finite_max(r[0], edge), -finite_min(r[0], -edge)});
      lines.push_back(make_series(model, model, "measured", t, r[0]));
      if (r.size() > 1) lines.push_back(make_series(model + " actuator", model, "secondary", t, r[1]));
      for (const GoalReport* rep : reports) {
        if (rep->model != m || !where_names(rep->where, axis.name)) continue;
        const bool steady = rep->where.find("steady state") != std::string::npos;
        const std::size_t k = steady ? r[0].size() - 1 : largest_deviation(r[0], {});
        lines.push_back(make_point("worst", model, "worst", t[k], r[0][k],
                                   value_label(*rep) + (steady ? " (steady state)" : "")));
      }
    }
    edge *= 1.15;
    // Both regions in one series, a gap between them: each closes on itself.
    Json above = bound_region("violates", ends, {limit, limit}, edge);
    const Json below = bound_region("violates", ends, {-limit, -limit}, -edge);
    above["x"].push_back(nullptr);
    above["y"].push_back(nullptr);
    for (const Json& v : below["x"]) above["x"].push_back(v);
    for (const Json& v : below["y"]) above["y"].push_back(v);
    panel["series"].push_back(std::move(above));
    panel["y_range"] = {plot_number(-edge), plot_number(edge)};
    for (auto& s : lines) panel["series"].push_back(std::move(s));
    panel["series"].push_back(make_series(fmt::format("limit +-{}", short_number(limit, 4)), "bound", "bound",
                                          {t.front(), t.back(), NAN, t.front(), t.back()},
                                          {limit, limit, NAN, -limit, -limit}));
    panel["series"].push_back(make_series("actuator range", "limit", "limit",
                                          {t.front(), t.back(), NAN, t.front(), t.back()},
                                          {config.actuator_upper, config.actuator_upper, NAN,
                                           config.actuator_lower, config.actuator_lower}));
    figure["panels"].push_back(std::move(panel));
  }
  return figure;
}

}  // namespace aerotune::report_detail
