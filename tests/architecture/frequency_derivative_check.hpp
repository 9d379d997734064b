// Derivatives of a ClosedLoopFrequencyResponse on its grid against central
// differences, shared by the evaluator's tests.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/frequency_evaluator.hpp"

namespace aerotune::testing {

// With respect to every parameter of `arch` (fixed ones too: the notch and
// filter derivatives exist) at every grid point of `fr` (built on `arch`):
// |d - fd| <= tol max(1e-8, |fd|) per model and parameter, skipping those
// zero both ways. Returns how many were compared.
inline int expect_grid_derivatives_match_finite_differences(Architecture& arch,
                                                           ClosedLoopFrequencyResponse& fr,
                                                           double tol) {
  std::vector<int> params(arch.num_parameters());
  for (int i = 0; i < arch.num_parameters(); ++i) params[i] = i;
  std::vector<Eigen::MatrixXcd> out, plus, minus;
  std::vector<std::vector<Eigen::MatrixXcd>> dout;
  int compared = 0;
  for (std::size_t k = 0; k < fr.grid().size(); ++k) {
    fr.evaluate_with_derivatives(static_cast<int>(k), params, out, dout);
    for (std::size_t j = 0; j < params.size(); ++j) {
      const double x0 = arch.parameter(params[j]).value;
      // Step balancing truncation (h^2) against rounding (eps / h).
      const double h = 1e-5 * std::max(1.0, std::abs(x0));
      arch.set_parameter(params[j], x0 + h);
      fr.evaluate(static_cast<int>(k), plus);
      arch.set_parameter(params[j], x0 - h);
      fr.evaluate(static_cast<int>(k), minus);
      arch.set_parameter(params[j], x0);
      for (int m = 0; m < arch.num_models(); ++m) {
        const Eigen::MatrixXcd fd = (plus[m] - minus[m]) / (2 * h);
        if (fd.norm() < 1e-9 && dout[m][j].norm() < 1e-9) continue;
        ++compared;
        EXPECT_LT((dout[m][j] - fd).norm() / std::max(1e-8, fd.norm()), tol)
            << arch.parameter_ref(params[j]).name << " model " << m << " w " << fr.grid()[k];
      }
    }
  }
  return compared;
}

}  // namespace aerotune::testing
