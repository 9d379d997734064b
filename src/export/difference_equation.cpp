#include "aerotune/export/difference_equation.hpp"

#include <fmt/format.h>

#include "aerotune/core/error.hpp"

namespace aerotune {

DifferenceEquation difference_equation(const StateSpace& sys, int output, int input) {
  if (output < 0 || output >= sys.num_outputs() || input < 0 || input >= sys.num_inputs()) {
    throw InputError(fmt::format("difference_equation: channel ({}, {}) outside a {}x{} system",
                                 output, input, sys.num_outputs(), sys.num_inputs()));
  }
  const int n = sys.num_states();
  const Eigen::MatrixXd& a = sys.a();
  const Eigen::VectorXd b = sys.b().col(input);
  const Eigen::RowVectorXd c = sys.c().row(output);
  const double d = sys.d()(output, input);
  // Faddeev-LeVerrier: adj(zI - A) = sum_k N_k z^(n-1-k), N_0 = I,
  // a_k = -tr(A N_(k-1)) / k, N_k = A N_(k-1) + a_k I.
  DifferenceEquation eq;
  eq.a.assign(n + 1, 0.0);
  eq.b.assign(n + 1, 0.0);
  eq.a[0] = 1.0;
  eq.b[0] = d;
  Eigen::MatrixXd nk = Eigen::MatrixXd::Identity(n, n);
  for (int k = 1; k <= n; ++k) {
    const Eigen::MatrixXd an = a * nk;
    eq.a[k] = -an.trace() / k;
    eq.b[k] = (c * nk * b)(0, 0) + d * eq.a[k];
    nk = an + eq.a[k] * Eigen::MatrixXd::Identity(n, n);
  }
  return eq;
}

}  // namespace aerotune
