// The frequency evaluator's 4 x 4 LU: its solve of several right-hand sides
// against Eigen's solve, and its AVX path against the scalar one bit for bit.
// The grid sweep's sixteen-lane LU and solve against the scalar ones, bit
// for bit, lane by lane, on every kind of lane at once: plain, interchanged,
// a zero pivot, zero multipliers (and a -0 they must leave), a non-finite
// entry.
#include "architecture/closure_lu.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstring>
#include <limits>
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

// Lane l's matrix of size n: the kinds above, by l % 6.
Eigen::MatrixXcd lane_matrix(int n, int l, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXcd m = Eigen::MatrixXcd::Identity(n, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) m(i, j) += cd(normal(rng), normal(rng));
  }
  switch (l % 6) {
    case 1:  // small leading entries: every step interchanges rows
      for (int j = 0; j < n; ++j) m(j, j) *= 1e-3;
      break;
    case 2:  // a zero first column: a zero pivot, no elimination at step 0
      m.col(0).setZero();
      break;
    case 3:  // zero multipliers below the first pivot, and a -0 they leave alone
      for (int i = 1; i < n; ++i) m(i, 0) = 0.0;
      if (n > 1) m(1, 1) = cd(-0.0, -0.0);
      break;
    case 4:  // an infinite entry
      m(n - 1, 0) = cd(std::numeric_limits<double>::infinity(), 1.0);
      break;
    default:
      break;
  }
  return m;
}

TEST(ClosureLu, LanesGiveTheScalarBits) {
  using closure_lu::kLanes;
  std::mt19937 rng(11);
  for (int n : {1, 2, 3, 4, 5, 8}) {
    const std::size_t nn = static_cast<std::size_t>(n) * n;
    std::vector<double> re(nn * kLanes), im(nn * kLanes), pivots(n * kLanes), inv_re(n * kLanes),
        inv_im(n * kLanes), x_re(n * kLanes), x_im(n * kLanes);
    std::vector<Eigen::MatrixXcd> lu(kLanes);
    std::vector<Eigen::VectorXcd> b(kLanes);
    for (int l = 0; l < kLanes; ++l) {
      lu[l] = lane_matrix(n, l, rng);
      b[l] = Eigen::VectorXcd::Random(n);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          re[(i * n + j) * kLanes + l] = lu[l](i, j).real();
          im[(i * n + j) * kLanes + l] = lu[l](i, j).imag();
        }
        x_re[i * kLanes + l] = b[l](i).real();
        x_im[i * kLanes + l] = b[l](i).imag();
      }
    }
    closure_lu::lu_factor_lanes(n, re.data(), im.data(), pivots.data(), inv_re.data(),
                                inv_im.data());
    closure_lu::lu_solve_lanes(n, re.data(), im.data(), pivots.data(), inv_re.data(),
                               inv_im.data(), x_re.data(), x_im.data());
    int interchanged = 0;
    for (int l = 0; l < kLanes; ++l) {
      std::vector<int> perm(n);
      Eigen::VectorXcd inverse(n), x(n);
      closure_lu::lu_factor<0>(lu[l].data(), n, perm.data(), inverse.data());
      closure_lu::lu_solve<0>(lu[l].data(), n, perm.data(), inverse.data(), b[l].data(), x.data());
      const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const std::size_t at = (i * n + j) * kLanes + l;
          EXPECT_TRUE(same(re[at], lu[l](i, j).real()) && same(im[at], lu[l](i, j).imag()))
              << "n " << n << " lane " << l << " LU(" << i << ", " << j << ")";
        }
        EXPECT_EQ(pivots[i * kLanes + l], perm[i]) << "n " << n << " lane " << l << " step " << i;
        if (perm[i] != i) ++interchanged;
        EXPECT_TRUE(same(inv_re[i * kLanes + l], inverse(i).real()) &&
                    same(inv_im[i * kLanes + l], inverse(i).imag()))
            << "n " << n << " lane " << l << " 1 / U(" << i << ", " << i << ")";
        EXPECT_TRUE(same(x_re[i * kLanes + l], x(i).real()) &&
                    same(x_im[i * kLanes + l], x(i).imag()))
            << "n " << n << " lane " << l << " x(" << i << ")";
      }
    }
    if (n > 1) {
      EXPECT_GT(interchanged, 0) << "n " << n;
    }
  }
}

}  // namespace
}  // namespace aerotune
