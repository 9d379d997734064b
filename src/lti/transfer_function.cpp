#include "aerotune/lti/transfer_function.hpp"

#include <cmath>

#include "aerotune/core/error.hpp"

namespace aerotune {

StateSpace transfer_function(const std::vector<double>& num, const std::vector<double>& den,
                             double sample_time) {
  for (double v : num) {
    if (!std::isfinite(v)) throw InputError("transfer function: a numerator coefficient is not finite");
  }
  for (double v : den) {
    if (!std::isfinite(v)) throw InputError("transfer function: a denominator coefficient is not finite");
  }
  if (den.empty() || den.front() == 0.0) {
    throw InputError("transfer function: the leading denominator coefficient must be nonzero");
  }
  if (num.empty()) throw InputError("transfer function: the numerator is empty");
  if (num.size() > den.size()) {
    throw InputError("transfer function: improper (the numerator's degree exceeds the denominator's)");
  }
  const int n = static_cast<int>(den.size()) - 1;
  // Monic denominator; numerator padded to n + 1 coefficients.
  std::vector<double> a(n + 1), beta(n + 1, 0.0);
  for (int i = 0; i <= n; ++i) a[i] = den[i] / den[0];
  for (std::size_t j = 0; j < num.size(); ++j) beta[n + 1 - num.size() + j] = num[j] / den[0];
  Eigen::MatrixXd am = Eigen::MatrixXd::Zero(n, n), b = Eigen::MatrixXd::Zero(n, 1),
                  c(1, n), d(1, 1);
  for (int i = 0; i < n; ++i) am(0, i) = -a[i + 1];
  for (int i = 1; i < n; ++i) am(i, i - 1) = 1.0;
  if (n > 0) b(0, 0) = 1.0;
  for (int i = 0; i < n; ++i) c(0, i) = beta[i + 1] - beta[0] * a[i + 1];
  d(0, 0) = beta[0];
  return StateSpace(am, b, c, d, sample_time);
}

}  // namespace aerotune
