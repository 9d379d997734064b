#include "aerotune/sim/manoeuvre.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

namespace {
constexpr double kEdgeTolerance = 1e-9;  // s: k Ts lands on an edge despite rounding
}  // namespace

void Manoeuvre::validate() const {
  if (!std::isfinite(amplitude))
    throw InputError(fmt::format("manoeuvre amplitude must be finite, got {}", amplitude));
  if (!(start >= 0.0) || !std::isfinite(start)) {
    throw InputError(fmt::format("manoeuvre start must be >= 0 s and finite, got {}", start));
  }
  if (!(pulse_width > 0.0) || !std::isfinite(pulse_width)) {
    throw InputError(
        fmt::format("manoeuvre pulse_width must be > 0 s and finite, got {}", pulse_width));
  }
  if (kind == ManoeuvreKind::kTable) {
    if (table.empty()) throw InputError("manoeuvre table has no points");
    for (std::size_t i = 0; i < table.size(); ++i) {
      if (!std::isfinite(table[i].first) || !std::isfinite(table[i].second)) {
        throw InputError(fmt::format("manoeuvre table point {} is not finite", i + 1));
      }
      if (i > 0 && !(table[i].first > table[i - 1].first)) {
        throw InputError(
            fmt::format("manoeuvre table times must increase strictly: point {} (t = {}) "
                        "is not after t = {}",
                        i + 1, table[i].first, table[i - 1].first));
      }
    }
  }
}

double Manoeuvre::value(double t) const {
  if (kind == ManoeuvreKind::kTable) {
    if (t <= table.front().first) return table.front().second;
    if (t >= table.back().first) return table.back().second;
    const auto hi =
        std::upper_bound(table.begin(), table.end(), t,
                         [](double v, const std::pair<double, double>& p) { return v < p.first; });
    const auto lo = hi - 1;
    const double w = (t - lo->first) / (hi->first - lo->first);
    return lo->second + w * (hi->second - lo->second);
  }
  // Time since start, in pulse widths; edges are right-continuous.
  const double s = (t - start + kEdgeTolerance) / pulse_width;
  if (s < 0.0) return 0.0;
  switch (kind) {
    case ManoeuvreKind::kStep:
      return amplitude;
    case ManoeuvreKind::kDoublet:
      return s < 1.0 ? amplitude : (s < 2.0 ? -amplitude : 0.0);
    case ManoeuvreKind::k3211:
      if (s < 3.0) return amplitude;
      if (s < 5.0) return -amplitude;
      if (s < 6.0) return amplitude;
      if (s < 7.0) return -amplitude;
      return 0.0;
    case ManoeuvreKind::kTable:
      break;
  }
  return 0.0;
}

Eigen::MatrixXd manoeuvre_inputs(const Diagram& diagram, const std::string& axis,
                                 const Manoeuvre& m, int samples) {
  m.validate();
  if (samples < 0)
    throw InputError(fmt::format("manoeuvre: samples must be >= 0, got {}", samples));
  std::vector<std::string> axes;
  const AxisSpec* loop = nullptr;
  for (const auto& l : diagram.axes) {
    axes.push_back(l.name);
    if (l.name == axis) loop = &l;
  }
  if (loop == nullptr) {
    throw InputError(fmt::format("manoeuvre: unknown axis '{}'{}", axis, did_you_mean(axis, axes)));
  }
  const auto it = std::find(diagram.inputs.begin(), diagram.inputs.end(), loop->command);
  if (it == diagram.inputs.end()) {
    throw InputError(fmt::format("manoeuvre: axis '{}' command '{}' is not an exogenous input",
                                 axis, loop->command));
  }
  const Eigen::Index col = it - diagram.inputs.begin();
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(samples, diagram.inputs.size());
  for (int k = 0; k < samples; ++k)
    u(k, col) = m.value(static_cast<double>(k) * diagram.sample_time);
  return u;
}

}  // namespace aerotune
