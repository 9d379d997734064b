// The pole figures (poles and stability goals): the closed-loop poles as
// equivalent continuous poles s = log(z) / Ts in the s-plane, the region the
// goal excludes shaded.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/text.hpp"
#include "aerotune/goals/goal_common.hpp"
#include "aerotune/lti/analysis.hpp"
#include "report/goal_figures.hpp"

namespace aerotune::report_detail {

namespace {

// The continuous equivalents of model m's closed-loop poles (z = 0, a pure
// delay, has none and is left out).
std::vector<std::complex<double>> s_poles(const Architecture& arch, int model) {
  const StateSpace cl = arch.closed_loop(model, {}, {});
  std::vector<std::complex<double>> out;
  for (const Pole& p : poles(cl)) {
    const std::complex<double> s = std::log(p.value) / arch.sample_time();
    if (std::isfinite(s.real()) && std::isfinite(s.imag())) out.push_back(s);
  }
  return out;
}

std::string point_label(const Json& point) { return point["labels"][0].get<std::string>(); }

struct PoleMeasure {
  double min_decay = std::numeric_limits<double>::quiet_NaN();
  double decay_scale = 1.0;
  double min_damping = std::numeric_limits<double>::quiet_NaN();
  double max_frequency_rad_s = std::numeric_limits<double>::quiet_NaN();

  // The goal's value of one pole (its header's formulas), the largest measure.
  double value(std::complex<double> s) const {
    double v = -std::numeric_limits<double>::infinity();
    if (std::isfinite(min_decay)) v = std::max(v, 1.0 + (s.real() + min_decay) / decay_scale);
    const double wn = std::abs(s);
    if (std::isfinite(min_damping) && wn > 0) v = std::max(v, 1.0 + (min_damping - (-s.real() / wn)));
    if (std::isfinite(max_frequency_rad_s)) v = std::max(v, wn / max_frequency_rad_s);
    return v;
  }
};

Json pole_figure(FigureContext& c, int goal, const GoalCommon& common, const PoleMeasure& measure,
                 const std::string& caption) {
  const Architecture& arch = c.architecture;
  const std::vector<int> models = resolve_models(common, arch);
  Json figure = make_figure(fmt::format("goal-{}", goal), common.name, "goals", caption, 1);
  Json panel = make_panel("closed-loop poles, s = log(z) / Ts", {"Re s (1/s)", false}, {"Im s (rad/s)", false});
  const double nyquist = kPi / arch.sample_time();
  // The default view: the poles within half the Nyquist rate of the origin,
  // where the loop's dynamics are; faster ones are a zoom out away.
  const double view = 0.5 * nyquist;
  std::vector<std::vector<std::complex<double>>> all;
  double re_min = -1.0, re_max = 0.0, im_max = 1.0;
  int off_view = 0;
  for (int m : models) {
    all.push_back(s_poles(arch, m));
    for (const auto& s : all.back()) {
      if (std::abs(s) > view) {
        ++off_view;
        continue;
      }
      re_min = std::min(re_min, s.real());
      re_max = std::max(re_max, s.real());
      im_max = std::max(im_max, std::abs(s.imag()));
    }
  }
  if (std::isfinite(measure.min_decay)) re_min = std::min(re_min, -measure.min_decay);
  const double span = re_max - re_min;
  const double x0 = re_min - 0.05 * span, x1 = re_max + 0.1 * span, y1 = 1.1 * im_max;
  if (std::isfinite(measure.min_decay)) {
    const double d = -measure.min_decay;
    panel["series"].push_back(make_series(
        fmt::format("excluded: decay < {} 1/s", short_number(measure.min_decay, 4)), "violation",
        "violation", {d, x1, x1, d, d}, {-y1, -y1, y1, y1, -y1}));
  }
  if (std::isfinite(measure.min_damping)) {
    // zeta < min_damping: the sector |angle s| < acos(-min_damping) about the positive real axis.
    const double phi = std::acos(-measure.min_damping);
    const double r = std::hypot(std::max(-x0, x1), y1) * 2.0;
    std::vector<double> x = {0.0}, y = {0.0};
    for (int j = 0; j <= 48; ++j) {
      const double a = -phi + 2.0 * phi * j / 48;
      x.push_back(r * std::cos(a));
      y.push_back(r * std::sin(a));
    }
    x.push_back(0.0);
    y.push_back(0.0);
    panel["series"].push_back(make_series(
        fmt::format("excluded: damping < {}", short_number(measure.min_damping, 4)), "violation",
        "violation", x, y));
  }
  if (std::isfinite(measure.max_frequency_rad_s)) {
    std::vector<double> x, y;
    for (int j = 0; j <= 96; ++j) {
      x.push_back(measure.max_frequency_rad_s * std::cos(kTwoPi * j / 96));
      y.push_back(measure.max_frequency_rad_s * std::sin(kTwoPi * j / 96));
    }
    panel["series"].push_back(make_series(
        fmt::format("bound |s| <= {} rad/s", short_number(measure.max_frequency_rad_s, 4)), "bound",
        "bound", x, y));
  }
  const std::vector<const GoalReport*> reports = c.reports(goal);
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    const std::string& model = arch.model_name(models[mi]);
    std::vector<double> x, y;
    std::size_t worst = 0;
    for (std::size_t k = 0; k < all[mi].size(); ++k) {
      x.push_back(all[mi][k].real());
      y.push_back(all[mi][k].imag());
      if (measure.value(all[mi][k]) > measure.value(all[mi][worst])) worst = k;
    }
    panel["series"].push_back(make_series(model, model, "poles", x, y));
    for (const GoalReport* r : reports) {
      if (r->model != models[mi] || all[mi].empty()) continue;
      Json point = make_point("worst", model, "worst", x[worst], y[worst],
                              fmt::format("{} at s = {}{:+.4g}i", value_label(*r), short_number(x[worst], 4), y[worst]));
      point["hover_only"] = true;  // slow poles crowd: the labels go in the notes
      panel["series"].push_back(std::move(point));
      panel["notes"].push_back("worst pole: " + point_label(panel["series"].back()));
    }
  }
  panel["x_range"] = {plot_number(x0), plot_number(x1)};
  panel["y_range"] = {plot_number(-y1), plot_number(y1)};
  if (off_view > 0) {
    panel["notes"].push_back(fmt::format(
        "{} pole(s) with |s| above half the Nyquist rate ({} rad/s) lie outside the view (zoom out)",
        off_view, short_number(view, 4)));
  }
  figure["panels"].push_back(std::move(panel));
  return figure;
}

}  // namespace

Json poles_figure(FigureContext& c, int goal, const PolesGoalConfig& config) {
  PoleMeasure m;
  m.min_decay = config.min_decay;
  m.decay_scale = config.decay_scale;
  m.min_damping = config.min_damping;
  m.max_frequency_rad_s = config.max_frequency_rad_s;
  return pole_figure(c, goal, config.common, m,
                     "Closed-loop poles of every model (the full loop: every block's and the "
                     "plant's states) against the goal's decay, damping and frequency bounds.");
}

Json stability_figure(FigureContext& c, int goal, const StabilityGoalConfig& config) {
  PoleMeasure m;
  m.min_decay = config.min_decay;
  m.decay_scale = config.decay_scale;
  return pole_figure(
      c, goal, config.common, m,
      fmt::format("Closed-loop poles of every model: each must decay at >= {} 1/s (left of the "
                  "shaded region); the slowest pole is marked.",
                  short_number(config.min_decay, 4)));
}

}  // namespace aerotune::report_detail
