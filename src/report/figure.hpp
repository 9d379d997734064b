// The figure description the report page draws (private to src/report):
// a figure is a grid of panels, a panel a set of series, each series a
// role the page maps to one style:
//   measured   the goal's measured curve (one colour per model)
//   reference  what it is compared with (dashed)
//   secondary  a related signal (dotted), e.g. the actuator beside u_ff
//   bound      the goal's bound (black)
//   limit      a fixed limit that is not the goal's (grey)
//   violation  a closed polygon: the region that violates the bound (shaded red)
//   gap        a closed polygon: the area between a response and its reference
//   band       a closed polygon: a confidence band (shaded grey)
//   markers    labelled points (crossovers, stops)
//   worst      labelled points where the goal's value is attained
//   poles      points drawn as crosses
// Coordinates keep kPlotDigits significant digits: the page carries the
// analysis at full precision beside them; a figure only needs to be drawn.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace aerotune::report_detail {

using Json = nlohmann::ordered_json;

inline constexpr int kPlotDigits = 6;

// `value` rounded to kPlotDigits significant digits; null when not finite
// (the page leaves a gap there).
Json plot_number(double value);
Json plot_numbers(const std::vector<double>& values);

// {"name", "group", "role", "x", "y"}: `group` ties series across panels
// (a model's name: one legend entry toggles it everywhere).
Json make_series(const std::string& name, const std::string& group, const std::string& role,
                 const std::vector<double>& x, const std::vector<double>& y);

struct Axis {
  std::string label;
  bool log = false;
};
// {"title", "x": {"label", "log"}, "y": {...}, "series": [], "notes": []}.
Json make_panel(const std::string& title, const Axis& x, const Axis& y);

// {"id", "title", "section", "caption", "columns", "panels": []}.
Json make_figure(const std::string& id, const std::string& title, const std::string& section,
                 const std::string& caption, int columns);

// The region between a bound curve (x ascending) and the line y = `edge`
// (above the curve for an upper bound, below for a lower one): a closed
// polygon for a `violation` series.
Json bound_region(const std::string& name, const std::vector<double>& x,
                  const std::vector<double>& y, double edge);

// The area between two curves on the same x: a closed polygon.
Json between(const std::string& name, const std::string& group, const std::string& role,
             const std::vector<double>& x, const std::vector<double>& lower,
             const std::vector<double>& upper);

// One labelled point (role "markers" or "worst").
Json make_point(const std::string& name, const std::string& group, const std::string& role,
                double x, double y, const std::string& label);

// Worst points of several models at one place (models with the same
// response) as one point: labels "model: text" with the same text become
// "model, model: text", the rest are joined with "; ".
void merge_coincident_points(Json& panel);

// Largest finite value of `values` (or `fallback` when there is none).
double finite_max(const std::vector<double>& values, double fallback);
double finite_min(const std::vector<double>& values, double fallback);

}  // namespace aerotune::report_detail
