// The frequency-domain figures: the margins, sensitivity and gain goals,
// and the loop Bode plots.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/text.hpp"
#include "aerotune/goals/goal_common.hpp"
#include "aerotune/lti/margins.hpp"
#include "report/goal_figures.hpp"

namespace aerotune::report_detail {

namespace {

double db(std::complex<double> h) { return 20.0 * std::log10(std::abs(h)); }

// Into (-360, 0]: the branch a Nichols chart centres on -180 deg.
double nichols_phase_deg(std::complex<double> l) {
  const double p = std::arg(l) * kRadToDeg;
  return p > 0.0 ? p - 360.0 : p;
}

// The phase of L along the grid, unwrapped, on the branch where the point
// nearest 0 dB lies in (-360, 0] (so the crossover sits by -180 deg).
std::vector<double> unwrapped_phase_deg(const std::vector<std::complex<double>>& l) {
  std::vector<double> phase(l.size());
  double offset = 0.0;
  std::size_t nearest = 0;
  for (std::size_t k = 0; k < l.size(); ++k) {
    double p = std::arg(l[k]) * kRadToDeg + offset;
    if (k > 0 && std::isfinite(phase[k - 1])) {
      while (p - phase[k - 1] > 180.0) { p -= 360.0; offset -= 360.0; }
      while (p - phase[k - 1] < -180.0) { p += 360.0; offset += 360.0; }
    }
    phase[k] = p;
    if (std::abs(db(l[k])) < std::abs(db(l[nearest]))) nearest = k;
  }
  if (!l.empty() && std::isfinite(phase[nearest])) {
    double s = 0.0;
    while (phase[nearest] + s > 0.0) s -= 360.0;
    while (phase[nearest] + s <= -360.0) s += 360.0;
    for (double& p : phase) p += s;
  }
  return phase;
}

// The phase of `l` on the branch nearest `near` (deg).
double phase_near(std::complex<double> l, double near) {
  double p = std::arg(l) * kRadToDeg;
  if (!std::isfinite(near)) return p;
  while (p - near > 180.0) p -= 360.0;
  while (p - near < -180.0) p += 360.0;
  return p;
}

// Linear interpolation of y(x) at `x0` on an ascending x (ends held).
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double x0) {
  if (x.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (x0 <= x.front()) return y.front();
  if (x0 >= x.back()) return y.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), x0) - x.begin());
  const double t = (x0 - x[k - 1]) / (x[k] - x[k - 1]);
  return y[k - 1] + t * (y[k] - y[k - 1]);
}

std::vector<std::complex<double>> loop_from_sensitivity(const std::vector<std::complex<double>>& s) {
  std::vector<std::complex<double>> l(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) l[k] = 1.0 / s[k] - 1.0;
  return l;
}

const Axis kHz{"frequency (Hz)", true};

// The Nichols panel of analysis point `i`: L per model, the excluded region,
// the worst points of `reports`.
Json nichols_panel(FigureContext& c, int i, const std::string& point, const std::vector<int>& models,
                   const MarginsGoalConfig& config, double alpha,
                   const std::vector<const GoalReport*>& reports) {
  Json panel = make_panel(fmt::format("Nichols plot of L at {}", point), {"phase of L (deg)", false},
                          {"|L| (dB)", false});
  std::vector<double> rx, ry;
  if (config.method == MarginsMethod::kDisk) {
    // |S - 1/2| > 1/alpha, mapped through L = 1/S - 1: a closed curve about -1.
    const int n = 96;
    for (int j = 0; j <= n; ++j) {
      const std::complex<double> s = 0.5 + std::polar(1.0 / alpha, kTwoPi * j / n);
      const std::complex<double> l = 1.0 / s - 1.0;
      rx.push_back(nichols_phase_deg(l));
      ry.push_back(db(l));
    }
  } else {
    const double pm = config.phase_margin_deg, gm = config.gain_margin_db;
    rx = {-180.0 - pm, -180.0 + pm, -180.0 + pm, -180.0 - pm, -180.0 - pm};
    ry = {-gm, -gm, gm, gm, -gm};
  }
  panel["series"].push_back(make_series(
      config.method == MarginsMethod::kDisk
          ? fmt::format("excluded: |S - 1/2| > 1/{}", short_number(alpha, 4))
          : fmt::format("excluded: within {} dB / {} deg of -1", short_number(config.gain_margin_db, 4),
                        short_number(config.phase_margin_deg, 4)),
      "violation", "violation", rx, ry));
  for (int m : models) {
    const std::vector<std::complex<double>> l = loop_from_sensitivity(c.points->on_grid(i, m));
    std::vector<double> gain(l.size());
    for (std::size_t k = 0; k < l.size(); ++k) gain[k] = db(l[k]);
    Json s = make_series(c.architecture.model_name(m), c.architecture.model_name(m), "measured",
                         unwrapped_phase_deg(l), gain);
    s["f"] = plot_numbers(c.grid_hz);
    panel["series"].push_back(std::move(s));
  }
  for (const GoalReport* r : reports) {
    if (!where_names(r->where, point) || !std::isfinite(r->frequency_hz)) continue;
    const std::complex<double> l = 1.0 / c.points->at(i, r->model, kTwoPi * r->frequency_hz) - 1.0;
    panel["series"].push_back(make_point("worst", r->model_name, "worst", nichols_phase_deg(l), db(l),
                                         fmt::format("{} at {} Hz", value_label(*r),
                                                     short_number(r->frequency_hz, 4))));
  }
  return panel;
}


// One channel of every model as measure(h) against an upper bound (bx, by),
// the region above it shaded out to `margin` beyond the largest value, and
// the worst points of `reports` whose `where` names `label`, re-evaluated
// exactly at their frequency.
Json bounded_panel(FigureContext& c, Channels& channels, int channel, const std::vector<int>& models,
                   const std::string& title, const std::string& y_label, const std::string& label,
                   double (*measure)(std::complex<double>), const std::vector<double>& bx,
                   const std::vector<double>& by, const std::string& bound_name, double margin,
                   const std::vector<const GoalReport*>& reports) {
  Json panel = make_panel(title, kHz, {y_label, false});
  double top = finite_max(by, 0.0);
  Json curves = Json::array();
  for (int m : models) {
    const auto& h = channels.on_grid(channel, m);
    std::vector<double> y(h.size());
    for (std::size_t k = 0; k < h.size(); ++k) y[k] = measure(h[k]);
    top = std::max(top, finite_max(y, top));
    curves.push_back(make_series(c.architecture.model_name(m), c.architecture.model_name(m), "measured",
                                 c.grid_hz, y));
  }
  panel["series"].push_back(bound_region("violates", bx, by, top + margin));
  for (auto& s : curves) panel["series"].push_back(std::move(s));
  panel["series"].push_back(make_series(bound_name, "bound", "bound", bx, by));
  for (const GoalReport* r : reports) {
    if (!where_names(r->where, label) || !std::isfinite(r->frequency_hz)) continue;
    const double v = measure(channels.at(channel, r->model, kTwoPi * r->frequency_hz));
    panel["series"].push_back(make_point(
        "worst", r->model_name, "worst", r->frequency_hz, v,
        fmt::format("{} at {} Hz", value_label(*r), short_number(r->frequency_hz, 4))));
  }
  return panel;
}

double distance_to_half(std::complex<double> s) { return std::abs(s - 0.5); }

}  // namespace

Json margins_figure(FigureContext& c, int goal, const MarginsGoalConfig& config) {
  const std::vector<std::string> points = goal_points(c, config.points);
  const std::vector<int> models = resolve_models(config.common, c.architecture);
  const bool disk = config.method == MarginsMethod::kDisk;
  const double alpha = disk ? required_disk_alpha(config.gain_margin_db, config.phase_margin_deg)
                            : std::numeric_limits<double>::quiet_NaN();
  const std::string caption =
      disk ? fmt::format("Disk margin: |S - 1/2| <= 1/alpha = {} guarantees {} dB and {} deg "
                         "(alpha = {}), loop at a time with every other loop closed; the Nichols "
                         "plot shows L = 1/S - 1 against the region the disk excludes.",
                         short_number(1.0 / alpha, 4), short_number(config.gain_margin_db, 4),
                         short_number(config.phase_margin_deg, 4), short_number(alpha, 4))
           : fmt::format("Classical margins: at least {} dB at every phase crossover and {} deg at "
                         "every gain crossover; the Nichols plot shows L = 1/S - 1 against the "
                         "region those margins exclude.",
                         short_number(config.gain_margin_db, 4), short_number(config.phase_margin_deg, 4));
  Json figure = make_figure(fmt::format("goal-{}", goal), config.common.name, "goals", caption, 2);
  const std::vector<const GoalReport*> reports = c.reports(goal);
  for (const std::string& point : points) {
    const int i = c.point_index(point);
    if (i < 0) continue;
    if (disk) {
      const std::vector<double> bx = {c.grid_hz.front(), c.grid_hz.back()};
      const std::vector<double> by = {1.0 / alpha, 1.0 / alpha};
      figure["panels"].push_back(bounded_panel(
          c, *c.points, i, models, fmt::format("|S - 1/2| at {}", point), "|S - 1/2|", point,
          distance_to_half, bx, by, fmt::format("bound 1/alpha = {}", short_number(1.0 / alpha, 4)),
          0.1 / alpha, reports));
    }
    figure["panels"].push_back(nichols_panel(c, i, point, models, config, alpha, reports));
  }
  return figure;
}

Json sensitivity_figure(FigureContext& c, int goal, const SensitivityGoalConfig& config) {
  const std::vector<std::string> points = goal_points(c, config.points);
  const std::vector<int> models = resolve_models(config.common, c.architecture);
  const BoundProfile bound = sensitivity_bound(config);
  Json figure = make_figure(fmt::format("goal-{}", goal), config.common.name, "goals",
                            "Sensitivity |S| at each analysis point (loop at a time, every other "
                            "loop closed) against its bound profile; above the bound is shaded.",
                            2);
  const std::vector<const GoalReport*> reports = c.reports(goal);
  const double f0 = c.grid_hz.front(), f1 = c.grid_hz.back();
  std::vector<double> bx = {f0}, by = {bound.gain_db(f0)};
  for (const BoundPoint& p : bound.points()) {
    if (p.frequency_hz > f0 && p.frequency_hz < f1) {
      bx.push_back(p.frequency_hz);
      by.push_back(p.gain_db);
    }
  }
  bx.push_back(f1);
  by.push_back(bound.gain_db(f1));
  for (const std::string& point : points) {
    const int i = c.point_index(point);
    if (i < 0) continue;
    figure["panels"].push_back(bounded_panel(c, *c.points, i, models, fmt::format("|S| at {}", point),
                                             "|S| (dB)", point, db, bx, by, "bound", 6.0, reports));
  }
  return figure;
}

Json gain_figure(FigureContext& c, int goal, const GainGoalConfig& config) {
  const std::vector<int> models = resolve_models(config.common, c.architecture);
  // The goal's pairs: its own, or each named axis's feedforward filter.
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const GainPair& p : config.pairs) pairs.emplace_back(p.from, p.to);
  if (pairs.empty()) {
    const auto axes = resolve_axes(
        config.axes, c.architecture, config.common.location,
        [](const AxisSpec& l) { return !l.feedforward_input.empty() && !l.feedforward_output.empty(); },
        "feedforward path (feedforward_input and feedforward_output)");
    for (int a : axes) {
      const AxisSpec& axis = c.architecture.diagram().axes[static_cast<std::size_t>(a)];
      pairs.emplace_back(axis.feedforward_input, axis.feedforward_output);
    }
  }
  Json figure = make_figure(
      fmt::format("goal-{}", goal), config.common.name, "goals",
      fmt::format("Closed-loop gain |H| between each pair of signals (every loop closed) against "
                  "the bound {} dB; above it is shaded.",
                  short_number(config.bound_db, 4)),
      2);
  if (pairs.empty()) return figure;
  Channels channels(c.architecture, pairs, c.grid_rad_s);
  const std::vector<const GoalReport*> reports = c.reports(goal);
  const std::vector<double> bx = {c.grid_hz.front(), c.grid_hz.back()};
  const std::vector<double> by = {config.bound_db, config.bound_db};
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const std::string label = pairs[p].first + " -> " + pairs[p].second;
    figure["panels"].push_back(bounded_panel(c, channels, static_cast<int>(p), models, label, "|H| (dB)", label,
                                             db, bx, by,
                                             fmt::format("bound {} dB", short_number(config.bound_db, 4)),
                                             6.0, reports));
  }
  return figure;
}

Json loop_figure(FigureContext& c, const std::string& point) {
  const int i = c.point_index(point);
  Json figure = make_figure(
      "loop-" + point, fmt::format("Loop at {}", point), "loops",
      fmt::format("Bode plot of the loop L = 1/S - 1 at {} (loop at a time, every other loop "
                  "closed): the gain margin at every phase crossover and the phase margin at every "
                  "gain crossover, as aerotune analyze reports them.",
                  point),
      1);
  Json magnitude = make_panel(fmt::format("|L| at {}", point), kHz, {"|L| (dB)", false});
  Json phase = make_panel(fmt::format("phase of L at {}", point), kHz, {"phase (deg)", false});
  const std::vector<double> ends = {c.grid_hz.front(), c.grid_hz.back()};
  magnitude["series"].push_back(make_series("0 dB", "limit", "limit", ends, {0.0, 0.0}));
  phase["series"].push_back(make_series("-180 deg", "limit", "limit", ends, {-180.0, -180.0}));
  for (const LoopAnalysis& la : c.analysis.loops) {
    if (la.point != point || i < 0) continue;
    const std::string& model = c.architecture.model_name(la.model);
    const std::vector<std::complex<double>> l = loop_from_sensitivity(c.points->on_grid(i, la.model));
    std::vector<double> gain(l.size());
    for (std::size_t k = 0; k < l.size(); ++k) gain[k] = db(l[k]);
    const std::vector<double> ph = unwrapped_phase_deg(l);
    magnitude["series"].push_back(make_series(model, model, "measured", c.grid_hz, gain));
    phase["series"].push_back(make_series(model, model, "measured", c.grid_hz, ph));
    const ClassicalMargins& cm = la.margins.classical;
    // Every crossover is marked (hover for its margin); the ones analyze
    // reports as the loop's gain and phase margin are labelled.
    for (const PhaseCrossover& p : cm.phase_crossovers) {
      const double f = p.frequency_rad_s / kTwoPi;
      Json m = make_point(
          "gain margin", model, "markers", f, db(p.loop),
          fmt::format("{}: GM {} dB at {} Hz", model, short_number(p.gain_margin_db, 4), short_number(f, 4)));
      m["show_label"] = p.frequency_rad_s == cm.gain_margin_rad_s;
      magnitude["series"].push_back(std::move(m));
    }
    for (const GainCrossover& g : cm.gain_crossovers) {
      const double f = g.frequency_rad_s / kTwoPi;
      Json m = make_point("phase margin", model, "markers", f, phase_near(g.loop, interpolate(c.grid_hz, ph, f)),
                          fmt::format("{}: PM {} deg at {} Hz", model, short_number(g.phase_margin_deg, 4),
                                      short_number(f, 4)));
      m["show_label"] = g.frequency_rad_s == cm.phase_margin_rad_s;
      phase["series"].push_back(std::move(m));
    }
    for (const ModelAnalysis& ma : c.analysis.models) {
      if (ma.model == la.model && !ma.stable) {
        magnitude["notes"].push_back(
            fmt::format("{}: the closed loop is unstable; its margins do not apply", model));
      }
    }
  }
  figure["panels"].push_back(std::move(magnitude));
  figure["panels"].push_back(std::move(phase));
  return figure;
}

}  // namespace aerotune::report_detail
