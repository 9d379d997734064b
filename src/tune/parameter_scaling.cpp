#include "tune/parameter_scaling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aerotune::tune_detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool finite_bound(double b) { return std::abs(b) < TuneOptions::kInfiniteBound; }

}  // namespace

VariableScaling::VariableScaling(const Eigen::VectorXd& start, const Eigen::VectorXd& lower,
                                 const Eigen::VectorXd& upper, ParameterScaling mode,
                                 double log_floor_fraction) {
  const int n = static_cast<int>(start.size());
  scales_.resize(n);
  for (int i = 0; i < n; ++i) {
    ParameterScale& s = scales_[i];
    const double x0 = start[i];
    const bool has_lower = finite_bound(lower[i]);
    const bool has_upper = finite_bound(upper[i]);
    s.lower = has_lower ? lower[i] : -kInf;
    s.upper = has_upper ? upper[i] : kInf;
    const bool positive = has_lower && lower[i] > 0.0 && mode == ParameterScaling::kAuto;
    if (positive && has_upper) {
      // A positive gain with finite bounds: equal steps in y are equal ratios in x.
      s.kind = ScaleKind::kLog;
      s.offset = std::log(lower[i]);
      s.scale = std::log(upper[i]) - s.offset;
    } else if (positive) {
      s.kind = ScaleKind::kLog;
      s.offset = std::log(x0);
      s.scale = 1.0;
    } else if (has_lower && has_upper && lower[i] == 0.0 && upper[i] > 0.0 &&
               mode == ParameterScaling::kAuto) {
      // A gain in [0, U]: log with a floor f, so y resolves small gains (a
      // decade of x takes a similar step in y above f) and 0 is reachable.
      s.kind = ScaleKind::kLog;
      s.shift = log_floor_fraction * upper[i];
      s.offset = std::log(s.shift);
      s.scale = std::log(upper[i] + s.shift) - s.offset;
    } else if (has_lower && has_upper) {
      s.kind = ScaleKind::kLinear;
      s.offset = lower[i];
      s.scale = upper[i] - lower[i];
    } else {
      s.kind = ScaleKind::kLinear;
      s.offset = x0;
      s.scale = std::max(std::abs(x0), 1.0);
    }
    s.y_lower = has_lower ? to_scaled(i, lower[i]) : -kInf;
    s.y_upper = has_upper ? to_scaled(i, upper[i]) : kInf;
    // Exact ends for the bounded maps (no rounding outside [0, 1]).
    if (has_lower && has_upper) {
      s.y_lower = 0.0;
      s.y_upper = 1.0;
    }
  }
}

double VariableScaling::to_physical(int i, double y) const {
  const ParameterScale& s = scales_[i];
  const double u = s.offset + s.scale * y;
  const double x = s.kind == ScaleKind::kLog ? std::exp(u) - s.shift : u;
  return std::clamp(x, s.lower, s.upper);
}

double VariableScaling::to_scaled(int i, double x) const {
  const ParameterScale& s = scales_[i];
  const double u = s.kind == ScaleKind::kLog ? std::log(x + s.shift) : x;
  return (u - s.offset) / s.scale;
}

double VariableScaling::derivative(int i, double y) const {
  const ParameterScale& s = scales_[i];
  if (s.kind == ScaleKind::kLinear) return s.scale;
  return s.scale * std::exp(s.offset + s.scale * y);
}

void VariableScaling::to_physical(const double* y, Eigen::VectorXd& x) const {
  x.resize(size());
  for (int i = 0; i < size(); ++i) x[i] = to_physical(i, y[i]);
}

void VariableScaling::to_scaled(const Eigen::VectorXd& x, double* y) const {
  for (int i = 0; i < size(); ++i) y[i] = to_scaled(i, x[i]);
}

}  // namespace aerotune::tune_detail
