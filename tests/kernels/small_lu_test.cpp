// The small LU: its solve of several right-hand sides against Eigen's, and
// its two layouts against each other, bit for bit, lane by lane, on every
// kind of lane at once: plain, interchanged, a zero pivot, zero multipliers
// (and a -0 they must leave), a non-finite entry.
#include "kernels/small_lu.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace aerotune {
namespace {

using namespace kernels;

using cd = std::complex<double>;

// A random 4 x 4 matrix (I - a loop-like term), or one whose pivots need
// every row interchange (small leading entries).
Eigen::MatrixXcd closure_like(unsigned seed, bool permuted) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXcd m = Eigen::MatrixXcd::Identity(4, 4);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) m(i, j) += cd(normal(rng), normal(rng));
  }
  if (permuted) {
    for (int j = 0; j < 4; ++j) m(j, j) *= 1e-3;
  }
  return m;
}

TEST(SmallLu, SolvesSeveralColumnsLikeEigen) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Eigen::MatrixXcd m = closure_like(seed, seed % 2 == 0);
    SmallLu lu;
    Eigen::Map<Eigen::MatrixXcd>(lu.matrix(4), 4, 4) = m;
    lu.factor();
    const Eigen::MatrixXcd b = Eigen::MatrixXcd::Random(4, 7);
    Eigen::MatrixXcd x = Eigen::MatrixXcd::Zero(4, 7);
    const std::vector<int> cols = {0, 2, 3, 5, 6};
    lu.solve_columns(b, cols.data(), static_cast<int>(cols.size()), x);
    const Eigen::MatrixXcd expected = m.fullPivLu().solve(b);
    for (int c = 0; c < 7; ++c) {
      const bool solved = c != 1 && c != 4;
      if (solved) {
        EXPECT_LT((x.col(c) - expected.col(c)).norm(), 1e-11 * expected.col(c).norm())
            << "seed " << seed << " column " << c;
      } else {
        EXPECT_EQ(x.col(c).norm(), 0.0) << "column " << c << " is not asked for";
      }
    }
    Eigen::MatrixXcd all;
    lu.solve(b, all);
    EXPECT_LT((all - expected).norm(), 1e-11 * expected.norm()) << "seed " << seed;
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

TEST(SmallLu, LanesGiveTheOneMatrixBits) {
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
    lu_factor_lanes(n, re.data(), im.data(), pivots.data(), inv_re.data(),
                                inv_im.data());
    lu_solve_lanes(n, re.data(), im.data(), pivots.data(), inv_re.data(),
                               inv_im.data(), x_re.data(), x_im.data());
    int interchanged = 0;
    for (int l = 0; l < kLanes; ++l) {
      std::vector<int> perm(n);
      Eigen::VectorXcd inverse(n), x(n);
      lu_factor<0>(lu[l].data(), n, perm.data(), inverse.data());
      lu_solve<0>(lu[l].data(), n, perm.data(), inverse.data(), b[l].data(), x.data());
      // Bit for bit, but any NaN for a NaN: which input NaN a product passes
      // on depends on the order the compiler gives its commuted operands.
      const auto same = [](double a, double b) {
        return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof a) == 0;
      };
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
            << "n " << n << " lane " << l << " x(" << i << ") " << x_re[i * kLanes + l] << "," << x_im[i * kLanes + l] << " vs " << x(i);
      }
    }
    if (n > 1) {
      EXPECT_GT(interchanged, 0) << "n " << n;
    }
  }
}

}  // namespace
}  // namespace aerotune
