#include "report/figure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace aerotune::report_detail {

Json plot_number(double value) {
  if (!std::isfinite(value)) return nullptr;
  return std::strtod(fmt::format("{:.{}g}", value, kPlotDigits).c_str(), nullptr);
}

Json plot_numbers(const std::vector<double>& values) {
  Json out = Json::array();
  for (double v : values) out.push_back(plot_number(v));
  return out;
}

Json make_series(const std::string& name, const std::string& group, const std::string& role,
                 const std::vector<double>& x, const std::vector<double>& y) {
  return {{"name", name}, {"group", group}, {"role", role}, {"x", plot_numbers(x)},
          {"y", plot_numbers(y)}};
}

Json make_panel(const std::string& title, const Axis& x, const Axis& y) {
  return {{"title", title},
          {"x", {{"label", x.label}, {"log", x.log}}},
          {"y", {{"label", y.label}, {"log", y.log}}},
          {"series", Json::array()},
          {"notes", Json::array()}};
}

Json make_figure(const std::string& id, const std::string& title, const std::string& section,
                 const std::string& caption, int columns) {
  return {{"id", id},         {"title", title},     {"section", section},
          {"caption", caption}, {"columns", columns}, {"panels", Json::array()}};
}

Json bound_region(const std::string& name, const std::vector<double>& x,
                  const std::vector<double>& y, double edge) {
  std::vector<double> px = x, py = y;
  for (auto i = x.size(); i-- > 0;) {
    px.push_back(x[i]);
    py.push_back(edge);
  }
  if (!x.empty()) {
    px.push_back(x.front());
    py.push_back(y.front());
  }
  return make_series(name, "violation", "violation", px, py);
}

Json between(const std::string& name, const std::string& group, const std::string& role,
             const std::vector<double>& x, const std::vector<double>& lower,
             const std::vector<double>& upper) {
  std::vector<double> px = x, py = upper;
  for (auto i = x.size(); i-- > 0;) {
    px.push_back(x[i]);
    py.push_back(lower[i]);
  }
  return make_series(name, group, role, px, py);
}

Json make_point(const std::string& name, const std::string& group, const std::string& role,
                double x, double y, const std::string& label) {
  Json s = make_series(name, group, role, {x}, {y});
  s["labels"] = Json::array({label});
  return s;
}

void merge_coincident_points(Json& panel) {
  Json kept = Json::array();
  std::vector<std::size_t> worst;  // indices into kept
  for (Json& s : panel["series"]) {
    if (s["role"] != "worst" || s["x"].size() != 1) {
      kept.push_back(std::move(s));
      continue;
    }
    bool merged = false;
    for (std::size_t w : worst) {
      Json& into = kept[w];
      if (into["x"] != s["x"] || into["y"] != s["y"]) continue;
      const std::string a = into["labels"][0], b = s["labels"][0];
      const auto ca = a.find(": "), cb = b.find(": ");
      into["labels"][0] = (ca != std::string::npos && cb != std::string::npos && a.substr(ca) == b.substr(cb))
                              ? a.substr(0, ca) + ", " + b
                              : a + "; " + b;
      into["group"] = "worst";
      merged = true;
      break;
    }
    if (!merged) {
      worst.push_back(kept.size());
      kept.push_back(std::move(s));
    }
  }
  panel["series"] = std::move(kept);
}

double finite_max(const std::vector<double>& values, double fallback) {
  double best = -INFINITY;
  for (double v : values) {
    if (std::isfinite(v)) best = std::max(best, v);
  }
  return std::isfinite(best) ? best : fallback;
}

double finite_min(const std::vector<double>& values, double fallback) {
  double best = INFINITY;
  for (double v : values) {
    if (std::isfinite(v)) best = std::min(best, v);
  }
  return std::isfinite(best) ? best : fallback;
}

}  // namespace aerotune::report_detail
