// A fit model's frequency response and its exact derivatives per parameter:
//
//   G(jw) = (C R B + D) E,   R = (jw I - A)^-1,   E = diag(e^{-jw tau_j}),
//   dG/dp = (C' R B + C R A' R B + C R B' + D') E
//           - jw G(:, j) on the column of input j when p is its delay tau_j,
//
// one LU of (jw I - A) per frequency, the derivative matrices taken as
// their non-zero entries (a physical parameter enters a few entries).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "aerotune/ident/fit_model.hpp"

namespace aerotune {

struct ModelFrequencyResponse {
  Eigen::MatrixXcd g;               // outputs x inputs
  std::vector<Eigen::MatrixXcd> dg;  // per differentiated parameter, in the evaluator's order
};

// Not thread-safe (holds scratch): one per thread.
class ModelFrequencyResponseEvaluator {
 public:
  // `parameters`: the indices to differentiate by (e.g. the free ones).
  ModelFrequencyResponseEvaluator(const FitModel& model, std::vector<int> parameters);

  // The matrices and their derivatives at `values` (NumericalError when not finite).
  void set_values(const Eigen::VectorXd& values);
  // The response at w (rad/s, >= 0). With derivatives false, out.dg is left
  // alone. Returns false (out.g then +inf) when jw is a pole of the model
  // to working precision.
  bool at_rad_s(double w, ModelFrequencyResponse& out, bool derivatives = true) const;

  const std::vector<int>& parameters() const { return parameters_; }

 private:
  struct Entry {
    int row = 0, col = 0;
    double value = 0.0;
  };
  struct SparseDerivative {
    std::vector<Entry> a, b, c, d;
  };

  const FitModel& model_;
  std::vector<int> parameters_;
  ModelMatrices m_;
  std::vector<SparseDerivative> derivatives_;
  std::vector<double> delays_;       // per input (s)
  std::vector<int> delay_input_of_;  // per differentiated parameter: the input it delays, or -1
};

}  // namespace aerotune
