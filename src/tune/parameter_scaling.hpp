// Map between a tunable parameter's physical value x and the optimiser
// variable y (TuneOptions::scaling documents the maps). Each map is smooth
// and strictly increasing, so bounds map to bounds and dx/dy > 0.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "aerotune/tune/tune_options.hpp"

namespace aerotune::tune_detail {

enum class ScaleKind {
  kLinear,  // y = (x - offset) / scale
  kLog,     // y = (ln(x + shift) - offset) / scale
};

struct ParameterScale {
  ScaleKind kind = ScaleKind::kLinear;
  double offset = 0.0;
  double scale = 1.0;
  double shift = 0.0;  // kLog: 0 for a positive gain, the floor f for a [0, U] gain
  double lower = 0.0, upper = 1.0;      // physical bounds (+-inf when infinite)
  double y_lower = 0.0, y_upper = 1.0;  // optimiser bounds (+-inf when infinite)
};

class VariableScaling {
 public:
  VariableScaling() = default;
  // `start` are the start values (physical); bounds with |b| >= kInfiniteBound are infinite.
  VariableScaling(const Eigen::VectorXd& start, const Eigen::VectorXd& lower,
                  const Eigen::VectorXd& upper, ParameterScaling mode,
                  double log_floor_fraction = 1e-3);
  int size() const { return static_cast<int>(scales_.size()); }
  const ParameterScale& scale(int i) const { return scales_[i]; }

  // Physical value of y_i, clamped into the physical bounds (a solver may
  // step a hair outside them).
  double to_physical(int i, double y) const;
  double to_scaled(int i, double x) const;
  // dx/dy at y (unclamped map: consistent with to_physical inside the bounds).
  double derivative(int i, double y) const;

  void to_physical(const double* y, Eigen::VectorXd& x) const;
  void to_scaled(const Eigen::VectorXd& x, double* y) const;

 private:
  std::vector<ParameterScale> scales_;
};

}  // namespace aerotune::tune_detail
