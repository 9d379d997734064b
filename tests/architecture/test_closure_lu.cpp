// The frequency evaluator's 4 x 4 LU: its solve of several right-hand sides
// against Eigen's solve, and its AVX path against the scalar one bit for bit.
#include "architecture/closure_lu.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

namespace aerotune {
namespace {

using cd = std::complex<double>;

struct Factored {
  Eigen::MatrixXcd m, lu;
  std::vector<int> perm = std::vector<int>(4);
  Eigen::VectorXcd inverse_diagonal = Eigen::VectorXcd(4);
};

// A random 4 x 4 matrix (I - a loop-like term), or one whose pivots need
// every row interchange (small leading entries).
Factored factored(unsigned seed, bool permuted) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Factored f;
  f.m = Eigen::MatrixXcd::Identity(4, 4);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) f.m(i, j) += cd(normal(rng), normal(rng));
  }
  if (permuted) {
    for (int j = 0; j < 4; ++j) f.m(j, j) *= 1e-3;
  }
  f.lu = f.m;
  closure_lu::lu_factor<4>(f.lu.data(), 4, f.perm.data(), f.inverse_diagonal.data());
  return f;
}

TEST(ClosureLu, SolvesSeveralColumnsLikeEigen) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Factored f = factored(seed, seed % 2 == 0);
    const Eigen::MatrixXcd b = Eigen::MatrixXcd::Random(4, 7);
    Eigen::MatrixXcd x = Eigen::MatrixXcd::Zero(4, 7);
    const std::vector<int> cols = {0, 2, 3, 5, 6};  // odd count: the last one alone
    closure_lu::solve4_columns(f.lu.data(), f.perm.data(), f.inverse_diagonal.data(), b.data(), 4,
                               cols.data(), static_cast<int>(cols.size()), x.data(), 4);
    const Eigen::MatrixXcd expected = f.m.fullPivLu().solve(b);
    for (int c = 0; c < 7; ++c) {
      const bool solved = c != 1 && c != 4;
      if (solved) {
        EXPECT_LT((x.col(c) - expected.col(c)).norm(), 1e-11 * expected.col(c).norm())
            << "seed " << seed << " column " << c;
      } else {
        EXPECT_EQ(x.col(c).norm(), 0.0) << "column " << c << " is not asked for";
      }
    }
  }
}

TEST(ClosureLu, EveryInstructionSetGivesTheScalarBits) {
  if (!closure_lu::available(closure_lu::Isa::kAvx)) GTEST_SKIP() << "no AVX on this processor";
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const Factored f = factored(seed, seed % 3 == 0);
    const Eigen::MatrixXcd b = Eigen::MatrixXcd::Random(4, 8) * 1e3;
    for (int ncols = 1; ncols <= 8; ++ncols) {
      std::vector<int> cols(ncols);
      for (int q = 0; q < ncols; ++q) cols[q] = (q * 3 + static_cast<int>(seed)) % 8;
      // Distinct columns: a repeated one would be written twice.
      std::sort(cols.begin(), cols.end());
      cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
      const int n = static_cast<int>(cols.size());
      Eigen::MatrixXcd scalar = Eigen::MatrixXcd::Zero(4, 8), avx = scalar;
      closure_lu::solve4_columns(closure_lu::Isa::kScalar, f.lu.data(), f.perm.data(),
                                 f.inverse_diagonal.data(), b.data(), 4, cols.data(), n,
                                 scalar.data(), 4);
      closure_lu::solve4_columns(closure_lu::Isa::kAvx, f.lu.data(), f.perm.data(),
                                 f.inverse_diagonal.data(), b.data(), 4, cols.data(), n,
                                 avx.data(), 4);
      EXPECT_EQ(std::memcmp(scalar.data(), avx.data(), sizeof(cd) * 32), 0)
          << "seed " << seed << ", " << n << " columns";
      EXPECT_GT(scalar.norm(), 0.0);
    }
  }
}

}  // namespace
}  // namespace aerotune
