// The model an identification fit adjusts (docs/identification.md, sec. 4):
// a vector of named parameters mapped to continuous state-space matrices
//
//   x' = A(p) x + B(p) u(t - tau),   y = C(p) x + D(p) u(t - tau)
//
// with their exact derivatives per parameter, and optionally a pure time
// delay tau_j on input j, itself one of the parameters (free or fixed).
// Deliberately two callbacks and plain data, so that any parametric model
// (a parametric model file, a model written in code) adapts to it in a few
// lines.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace aerotune {

struct ModelMatrices {
  Eigen::MatrixXd a, b, c, d;
};

struct FitParameter {
  std::string name;
  double value = 0.0;  // the start of a fit
  // Bounds the fit stays inside (infinite when absent); lower <= value <= upper.
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  bool free = true;  // false: held at `value`
  // A free parameter fitted to time records after the frequency fit (the
  // couplings), held during it (model_identification.hpp).
  bool time_stage = false;
};

struct FitModel {
  std::vector<std::string> inputs, outputs;  // channel names: the columns of B, rows of C
  std::vector<FitParameter> parameters;
  // Per input, the index of the parameter that is its delay (s, >= 0), or
  // -1 for none; empty: no delays. A delay parameter usually appears in no
  // matrix (its matrix derivatives are then zero).
  std::vector<int> input_delays;
  // (A, B, C, D) at `values` (one per parameter), in the shapes
  // n x n, n x inputs, outputs x n, outputs x inputs.
  std::function<ModelMatrices(const Eigen::VectorXd& values)> matrices;
  // d(A, B, C, D) / d values[k] at `values`; a 0 x 0 matrix stands for zero.
  std::function<ModelMatrices(const Eigen::VectorXd& values, int k)> derivative;

  int num_parameters() const { return static_cast<int>(parameters.size()); }
  Eigen::VectorXd values() const;        // every parameter's `value`
  std::vector<int> free_parameters() const;  // indices, in order
  // The delay of input j at `values` (0 when it has none).
  double delay(const Eigen::VectorXd& values, int input) const;
  int input_index(const std::string& name) const;   // InputError with did-you-mean
  int output_index(const std::string& name) const;  // InputError with did-you-mean
  int parameter_index(const std::string& name) const;

  // Throws InputError naming the first problem: a missing callback, a
  // repeated or empty name, a start outside its bounds or not finite, a
  // delay index out of range or a negative delay, matrices at the start
  // values of inconsistent or wrong shapes, or not finite.
  void validate() const;
  // The matrices at `values`, checked for shapes and finiteness
  // (NumericalError when not finite: e.g. a time constant of 0 in a divisor).
  ModelMatrices evaluate(const Eigen::VectorXd& values) const;
};

}  // namespace aerotune
