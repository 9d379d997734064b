#include "aerotune/lti/largest_singular_value.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace aerotune {

namespace {

// Newton's step for the characteristic polynomial p of the symmetric
// tridiagonal matrix (diagonal a, subdiagonal b) at x: p(x)/p'(x), from the
// pivots q_i of T - x I (p = prod q_i, so p'/p = sum q_i'/q_i).
double newton_step(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double x) {
  double q = 0.0, dq = 0.0, ratio = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (i == 0) {
      q = a(0) - x;
      dq = -1.0;
    } else {
      const double r = 1.0 / q, b2 = b(i - 1) * b(i - 1);
      const double q_next = (a(i) - x) - b2 * r;
      dq = -1.0 + b2 * dq * r * r;
      q = q_next;
    }
    ratio += dq / q;
  }
  return 1.0 / ratio;
}

}  // namespace

double largest_singular_value(const Eigen::MatrixXcd& g) {
  if (g.size() == 0) return 0.0;
  if (g.rows() == 1 || g.cols() == 1) return g.norm();
  thread_local Eigen::MatrixXcd gram;
  thread_local Eigen::Tridiagonalization<Eigen::MatrixXcd> tri;
  // Scaled to a largest entry of 1, so that the Gram matrix neither
  // overflows nor underflows.
  if (!g.allFinite()) {
    return g.hasNaN() ? std::numeric_limits<double>::quiet_NaN()
                      : std::numeric_limits<double>::infinity();
  }
  const double scale = std::sqrt(g.cwiseAbs2().maxCoeff());  // no hypot per entry
  if (!(scale > 0.0)) return 0.0;
  if (g.rows() <= g.cols()) {
    gram.noalias() = (g / scale) * (g / scale).adjoint();
  } else {
    gram.noalias() = (g / scale).adjoint() * (g / scale);
  }
  // A unitary reduction to a real tridiagonal T (Householder), then the
  // largest eigenvalue of T alone: Newton's method on its characteristic
  // polynomial from above the largest root decreases monotonically to it,
  // since every root is real (T - x I stays negative definite on the way, so
  // no pivot vanishes). A full QR iteration of every eigenvalue costs several
  // times more at these sizes.
  tri.compute(gram);
  const Eigen::VectorXd a = tri.diagonal();
  const Eigen::VectorXd b = tri.subDiagonal();
  const Eigen::Index n = a.size();
  // Start above lambda_max: the largest Gershgorin row bound.
  double x = a.maxCoeff();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double r = (i > 0 ? std::abs(b(i - 1)) : 0.0) + (i + 1 < n ? std::abs(b(i)) : 0.0);
    x = std::max(x, a(i) + r);
  }
  x *= 1.0 + 4.0 * std::numeric_limits<double>::epsilon();  // strictly above
  const double floor = a.maxCoeff();  // a Rayleigh quotient: lambda_max >= it
  for (int it = 0; it < 200; ++it) {
    const double next = x - newton_step(a, b, x);
    // Monotone in exact arithmetic; a step that does not decrease is rounding.
    if (!(next < x)) break;
    if (next <= floor) {
      x = std::max(next, floor);
      break;
    }
    const bool done = x - next <= 2.0 * std::numeric_limits<double>::epsilon() * next;
    x = next;
    if (done) break;
  }
  return scale * std::sqrt(std::max(0.0, x));
}

}  // namespace aerotune
