// The split of a state matrix by its pattern, against patterns whose
// components are known, and the eigenvalues by blocks against the dense
// QR iteration.
#include "aerotune/lti/state_blocks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "lti/test_systems.hpp"

namespace aerotune {
namespace {

// 0 <-> 2 (a cycle), 2 -> 4 (x4 reads x2), 1 alone, 3 <-> 5.
Eigen::MatrixXd known_pattern() {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(6, 6);
  a(0, 2) = 1.0;
  a(2, 0) = -2.0;
  a(4, 2) = 0.5;
  a(1, 1) = -3.0;
  a(3, 5) = 1.0;
  a(5, 3) = -4.0;
  a(5, 5) = -0.1;
  return a;
}

TEST(StateBlocks, DecoupledBlocksAreTheWeaklyConnectedComponents) {
  const StateBlocks blocks = decoupled_blocks(known_pattern());
  const StateBlocks expected = {{0, 2, 4}, {1}, {3, 5}};
  EXPECT_EQ(blocks, expected);
}

TEST(StateBlocks, StronglyConnectedBlocksSplitTheOneWayCoupling) {
  StateBlocks blocks = strongly_connected_blocks(known_pattern());
  std::sort(blocks.begin(), blocks.end());
  const StateBlocks expected = {{0, 2}, {1}, {3, 5}, {4}};
  EXPECT_EQ(blocks, expected);
}

TEST(StateBlocks, AChainIsOneDecoupledBlockOfSingleStateComponents) {
  // x_{i+1} reads x_i for 2000 states (the iterative search's depth).
  const int n = 2000;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) a(i + 1, i) = 1.0;
  EXPECT_EQ(strongly_connected_blocks(a).size(), static_cast<std::size_t>(n));
  EXPECT_EQ(decoupled_blocks(a).size(), 1u);
}

// Eigenvalues sorted by real, then imaginary part, for comparison.
std::vector<std::complex<double>> sorted(const Eigen::VectorXcd& v) {
  std::vector<std::complex<double>> out(v.data(), v.data() + v.size());
  std::sort(out.begin(), out.end(), [](auto x, auto y) {
    return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
  });
  return out;
}

TEST(StateBlocks, EigenvaluesByBlocksMatchTheDenseQrIteration) {
  // Three dense random blocks, coupled one way (block triangular), in a
  // scrambled state order.
  std::mt19937 rng(7);
  const int n = 30;
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(n, n);
  t.block(0, 0, 8, 8) = testing::random_matrix(8, 8, rng);
  t.block(8, 8, 12, 12) = testing::random_matrix(12, 12, rng);
  t.block(20, 20, 10, 10) = testing::random_matrix(10, 10, rng);
  t.block(8, 0, 12, 8) = testing::random_matrix(12, 8, rng);   // block 2 reads block 1
  t.block(20, 8, 10, 12) = testing::random_matrix(10, 12, rng);  // block 3 reads block 2
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = (7 * i) % n;
  const Eigen::MatrixXd a = t(order, order);
  EXPECT_EQ(strongly_connected_blocks(a).size(), 3u);
  const auto by_blocks = sorted(eigenvalues_by_blocks(a));
  const auto dense = sorted(Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues());
  ASSERT_EQ(by_blocks.size(), dense.size());
  for (std::size_t i = 0; i < dense.size(); ++i) {
    EXPECT_LT(std::abs(by_blocks[i] - dense[i]), 1e-12 * (1.0 + std::abs(dense[i]))) << i;
  }
}

}  // namespace
}  // namespace aerotune
