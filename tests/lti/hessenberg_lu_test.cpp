// HessenbergLu against a dense complex LU of the same shifted matrix, for the
// solve and the conjugate-transpose solve, with and without row swaps.
#include "aerotune/lti/hessenberg_lu.hpp"

#include <gtest/gtest.h>

#include <random>

namespace aerotune {
namespace {

using Complex = std::complex<double>;

Eigen::MatrixXd random_hessenberg(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i <= std::min(j + 1, n - 1); ++i) h(i, j) = normal(rng);
  }
  return h;
}

Eigen::VectorXcd random_vector(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXcd v(n);
  for (int i = 0; i < n; ++i) v(i) = Complex(normal(rng), normal(rng));
  return v;
}

TEST(HessenbergLu, SolvesMatchDenseLu) {
  for (int n : {1, 2, 5, 34}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      Eigen::MatrixXd h = random_hessenberg(n, seed);
      // Below the first subdiagonal is ignored: garbage there must not matter.
      Eigen::MatrixXd h_garbage = h;
      for (int j = 0; j < n; ++j) {
        for (int i = j + 2; i < n; ++i) h_garbage(i, j) = 1e3;
      }
      const Complex shift(0.3 * seed, -0.2);
      Eigen::MatrixXcd m = h.cast<Complex>();
      m.diagonal().array() -= shift;
      const Eigen::PartialPivLU<Eigen::MatrixXcd> dense(m);
      HessenbergLu lu;
      lu.compute(h_garbage, shift);
      ASSERT_EQ(lu.size(), n);
      const Eigen::VectorXcd b = random_vector(n, seed + 100);
      Eigen::VectorXcd x = b, y = b;
      lu.solve_in_place(x);
      lu.solve_adjoint_in_place(y);
      const Eigen::VectorXcd x_dense = dense.solve(b);
      const Eigen::VectorXcd y_dense = dense.adjoint().solve(b);
      EXPECT_LT((x - x_dense).norm(), 1e-10 * x_dense.norm()) << "n " << n << " seed " << seed;
      EXPECT_LT((y - y_dense).norm(), 1e-10 * y_dense.norm()) << "n " << n << " seed " << seed;
      // And the residuals themselves, independent of the dense path.
      EXPECT_LT((m * x - b).norm(), 1e-11 * b.norm() * std::max(1.0, m.norm() * x.norm() / b.norm()));
      EXPECT_LT((m.adjoint() * y - b).norm(),
                1e-11 * b.norm() * std::max(1.0, m.norm() * y.norm() / b.norm()));
    }
  }
}

// A zero diagonal forces a row swap at every step (each subdiagonal entry is
// the larger pivot candidate).
TEST(HessenbergLu, PivotsOnEverySubdiagonal) {
  const int n = 6;
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) h(i + 1, i) = 2.0 + i;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) h(i, j) = 0.1 * (i + 1) - 0.05 * j;
  }
  h(0, n - 1) = 1.0;
  Eigen::MatrixXcd m = h.cast<Complex>();
  HessenbergLu lu;
  lu.compute(h, Complex(0.0, 0.0));
  const Eigen::VectorXcd b = random_vector(n, 7);
  Eigen::VectorXcd x = b, y = b;
  lu.solve_in_place(x);
  lu.solve_adjoint_in_place(y);
  EXPECT_LT((m * x - b).norm(), 1e-12 * x.norm() * m.norm());
  EXPECT_LT((m.adjoint() * y - b).norm(), 1e-12 * y.norm() * m.norm());
}

}  // namespace
}  // namespace aerotune
