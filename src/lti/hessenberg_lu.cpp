#include "aerotune/lti/hessenberg_lu.hpp"

#include <algorithm>

#include "kernels/complex_arithmetic.hpp"

namespace aerotune {

using kernels::abs1;
using kernels::complex_mul;
using kernels::complex_reciprocal;

void HessenbergLu::compute(const Eigen::MatrixXd& h, std::complex<double> shift) {
  const Eigen::Index n = h.rows();
  u_.resize(n, n);
  l_.setZero(n > 0 ? n - 1 : 0);
  swapped_.assign(static_cast<std::size_t>(n > 0 ? n - 1 : 0), 0);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index last = std::min<Eigen::Index>(j + 1, n - 1);
    for (Eigen::Index i = 0; i <= last; ++i) u_(i, j) = h(i, j);
    for (Eigen::Index i = last + 1; i < n; ++i) u_(i, j) = 0.0;
    u_(j, j) -= shift;
  }
  // E_k = L_k P_k, applied for k = 0 .. n-2, takes H - sI to U.
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    if (abs1(u_(k + 1, k)) > abs1(u_(k, k))) {
      for (Eigen::Index j = k; j < n; ++j) std::swap(u_(k, j), u_(k + 1, j));
      swapped_[static_cast<std::size_t>(k)] = 1;
    }
    const std::complex<double> pivot = u_(k, k), below = u_(k + 1, k);
    u_(k + 1, k) = 0.0;
    if (below == 0.0) continue;  // nothing to eliminate (pivot = 0 implies below = 0 here)
    const std::complex<double> l = complex_mul(below, complex_reciprocal(pivot));
    l_(k) = l;
    for (Eigen::Index j = k + 1; j < n; ++j) u_(k + 1, j) -= complex_mul(l, u_(k, j));
  }
}

void HessenbergLu::solve_in_place(Eigen::VectorXcd& x) const {
  const Eigen::Index n = u_.rows();
  // x := E x, then U^-1 x.
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    if (swapped_[static_cast<std::size_t>(k)]) std::swap(x(k), x(k + 1));
    x(k + 1) -= complex_mul(l_(k), x(k));
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    std::complex<double> sum = x(i);
    for (Eigen::Index j = i + 1; j < n; ++j) sum -= complex_mul(u_(i, j), x(j));
    x(i) = sum / u_(i, i);
  }
}

void HessenbergLu::solve_adjoint_in_place(Eigen::VectorXcd& x) const {
  const Eigen::Index n = u_.rows();
  // (H - sI)^H = U^H E^-H: first U^-H x (forward, U^H lower), then E^H x,
  // E^H = E_0^H ... E_{n-2}^H with E_k^H = P_k L_k^H.
  for (Eigen::Index i = 0; i < n; ++i) {
    std::complex<double> sum = x(i);
    for (Eigen::Index j = 0; j < i; ++j) sum -= complex_mul(std::conj(u_(j, i)), x(j));
    x(i) = sum / std::conj(u_(i, i));
  }
  for (Eigen::Index k = n - 2; k >= 0; --k) {
    x(k) -= complex_mul(std::conj(l_(k)), x(k + 1));
    if (swapped_[static_cast<std::size_t>(k)]) std::swap(x(k), x(k + 1));
  }
}

}  // namespace aerotune
