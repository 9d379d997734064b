// The largest singular value (Gram matrix, tridiagonal Newton) against
// Eigen's Jacobi SVD, an independent path, and closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "aerotune/lti/largest_singular_value.hpp"

namespace aerotune {
namespace {

TEST(LargestSingularValue, MatchesTheJacobiSvdOnRandomMatrices) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 200; ++trial) {
    const int rows = 1 + trial % 12, cols = 1 + (trial / 12) % 12;
    Eigen::MatrixXcd g(rows, cols);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) g(i, j) = {nd(rng), nd(rng)};
    }
    if (trial % 5 == 0) g *= 1e-150;  // far from 1: no overflow or underflow of the Gram matrix
    if (trial % 7 == 0) g.col(0) = g.col(cols - 1);  // rank-deficient when cols > 1
    const double svd = Eigen::JacobiSVD<Eigen::MatrixXcd>(g).singularValues()(0);
    EXPECT_NEAR(largest_singular_value(g) / svd, 1.0, 1e-13) << rows << " x " << cols;
  }
}

TEST(LargestSingularValue, RepeatedZeroAndEmptyCases) {
  // Three equal singular values: Newton meets a triple root (linear convergence).
  Eigen::MatrixXcd g = Eigen::MatrixXcd::Identity(3, 3) * std::complex<double>(0.0, 3.0);
  EXPECT_NEAR(largest_singular_value(g), 3.0, 3.0 * 1e-15);
  // Diagonal with a unitary rotation: singular values 5, 2.
  Eigen::MatrixXcd u(2, 2);
  u << 0.6, std::complex<double>(0.0, 0.8), std::complex<double>(0.0, 0.8), 0.6;
  Eigen::MatrixXcd d = Eigen::MatrixXcd::Zero(2, 2);
  d(0, 0) = 2.0;
  d(1, 1) = 5.0;
  EXPECT_NEAR(largest_singular_value(u * d), 5.0, 5.0 * 1e-15);
  EXPECT_EQ(largest_singular_value(Eigen::MatrixXcd::Zero(4, 3)), 0.0);
  EXPECT_EQ(largest_singular_value(Eigen::MatrixXcd(0, 3)), 0.0);
  // A response that is not a number stays one (the callers report it).
  g(1, 2) = std::complex<double>(std::nan(""), 0.0);
  EXPECT_TRUE(std::isnan(largest_singular_value(g)));
}

}  // namespace
}  // namespace aerotune
