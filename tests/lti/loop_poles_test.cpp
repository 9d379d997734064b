// The poles of a loop closed around a large plant from its small
// determinant, against the dense QR iteration on the whole closed loop,
// and its eigenvectors against their definition.
#include "aerotune/lti/loop_poles.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/lti/discretize.hpp"
#include "lti/test_systems.hpp"

namespace aerotune {
namespace {

using Complex = std::complex<double>;

// A plant of decoupled blocks: a dense random 8-state block and 60 lightly
// damped modes (10-40 Hz, zeta 0.02), 3 inputs, 2 outputs, ZOH at 0.01 s.
StateSpace large_plant(unsigned seed) {
  std::mt19937 rng(seed);
  const StateSpace rigid = testing::random_stable_system(8, 3, 2, seed, 0.2, 20.0);
  const int modes = 60, n = 8 + 2 * modes;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n), b(n, 3), c(2, n);
  a.topLeftCorner(8, 8) = rigid.a();
  b.topRows(8) = rigid.b();
  c.leftCols(8) = rigid.c();
  for (int i = 0; i < modes; ++i) {
    const double w = kTwoPi * (10.0 + 30.0 * i / (modes - 1));
    const int e = 8 + 2 * i;
    a(e, e + 1) = 1.0;
    a(e + 1, e) = -w * w;
    a(e + 1, e + 1) = -0.04 * w;
    b.middleRows(e, 2) = testing::random_matrix(2, 3, rng);
    c.middleCols(e, 2) = testing::random_matrix(2, 2, rng);
  }
  return discretize(StateSpace(a, b, c, Eigen::MatrixXd::Zero(2, 3)), 0.01);
}

// The loop: a 5-state controller from y to u with feedthrough, a 2-state
// filter upstream of it (outside the loop) and a 1-state filter reading y
// (downstream, outside too). States [filter up, controller, filter down, plant].
struct Loop {
  Eigen::MatrixXd a;
  int first = 0;
};

Loop close_loop(const StateSpace& plant, unsigned seed) {
  std::mt19937 rng(seed);
  const StateSpace k = discretize(testing::random_stable_system(5, 2, 3, seed + 1, 1.0, 30.0), 0.01);
  const Eigen::MatrixXd ck = 0.05 * k.c(), dk = 0.05 * k.d();
  const int n = plant.num_states(), nk = 5, first = 2 + nk + 1;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(first + n, first + n);
  a(0, 0) = 0.9;
  a(0, 1) = 0.05;
  a(1, 1) = 0.8;                                                   // filter up
  a.block(2, 0, nk, 2) = testing::random_matrix(nk, 2, rng);       // it feeds the controller
  a.block(2, 2, nk, nk) = k.a();
  a.block(2, first, nk, n) = k.b() * plant.c();
  a(7, 7) = 0.5;
  a.block(7, first, 1, n) = Eigen::RowVectorXd::Ones(2) * plant.c();  // filter down reads y
  a.block(first, 2, n, nk) = plant.b() * ck;
  a.block(first, first, n, n) = plant.a() + plant.b() * dk * plant.c();
  return {a, first};
}

// Largest distance of `values` to the dense eigenvalues, each matched once,
// relative to max(1, |z|).
double worst_match(const Eigen::VectorXcd& values, const Eigen::MatrixXd& a) {
  const Eigen::VectorXcd dense = Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues();
  EXPECT_EQ(values.size(), dense.size());
  std::vector<char> used(values.size(), 0);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < dense.size(); ++i) {
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < values.size(); ++j) {
      if (!used[j] && (best < 0 || std::abs(values(j) - dense(i)) < std::abs(values(best) - dense(i)))) best = j;
    }
    if (best < 0) return INFINITY;
    used[best] = 1;
    worst = std::max(worst, std::abs(values(best) - dense(i)) / std::max(1.0, std::abs(dense(i))));
  }
  return worst;
}

TEST(LoopPoles, EveryPoleOfTheLoopMatchesTheDenseQrIteration) {
  const StateSpace plant = large_plant(3);
  LoopPoles poles(plant);
  EXPECT_EQ(poles.num_modal_states(), plant.num_states());
  const Loop loop = close_loop(plant, 4);
  ASSERT_TRUE(poles.set_loop(loop.a, loop.first));
  EXPECT_EQ(poles.outside_states(), (std::vector<int>{0, 1, 7}));
  Eigen::VectorXcd values;
  LoopPolesSummary summary;
  ASSERT_TRUE(poles.eigenvalues(values, Eigen::VectorXcd(), &summary));
  EXPECT_LT(worst_match(values, loop.a), 1e-10) << summary.sweeps << " sweeps";
  // Started from the poles themselves, it stays there.
  Eigen::VectorXcd again;
  ASSERT_TRUE(poles.eigenvalues(again, values));
  EXPECT_LT(worst_match(again, loop.a), 1e-10);
}

TEST(LoopPoles, EigenvectorsSatisfyTheirDefinition) {
  const StateSpace plant = large_plant(5);
  LoopPoles poles(plant);
  const Loop loop = close_loop(plant, 6);
  ASSERT_TRUE(poles.set_loop(loop.a, loop.first));
  Eigen::VectorXcd values, v, w;
  ASSERT_TRUE(poles.eigenvalues(values));
  const double scale = loop.a.norm();
  int in_loop = 0, outside = 0;
  for (Eigen::Index k = 0; k < values.size(); ++k) {
    const auto kind = poles.eigenvectors(values(k), v, w);
    ASSERT_NE(kind, LoopPoles::Eigenvectors::kNone) << values(k);
    if (kind == LoopPoles::Eigenvectors::kOutside) {
      // The outside block's own eigenvectors.
      const std::vector<int>& o = poles.outside_states();
      const Eigen::MatrixXd a_oo = loop.a(o, o);
      const Eigen::VectorXcd vo = v(o), wo = w(o);
      EXPECT_LT((a_oo * vo - values(k) * vo).norm(), 1e-12 * a_oo.norm() * vo.norm());
      EXPECT_LT((a_oo.transpose() * wo - std::conj(values(k)) * wo).norm(), 1e-12 * a_oo.norm() * wo.norm());
      ++outside;
      continue;
    }
    ++in_loop;
    EXPECT_LT((loop.a * v - values(k) * v).norm(), 1e-9 * scale * v.norm()) << values(k);
    EXPECT_LT((loop.a.transpose() * w - std::conj(values(k)) * w).norm(), 1e-9 * scale * w.norm())
        << values(k);
  }
  EXPECT_EQ(outside, 3);
  EXPECT_EQ(in_loop, values.size() - 3);
}

TEST(LoopPoles, TheReducedFormAppliesTheClosedLoop) {
  const StateSpace plant = large_plant(9);
  LoopPoles poles(plant);
  const Loop loop = close_loop(plant, 10);
  ASSERT_TRUE(poles.set_loop(loop.a, loop.first));
  EXPECT_LT(poles.structure_residual(), 1e-14);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd x = testing::random_matrix(static_cast<int>(loop.a.rows()), 1, rng);
    Eigen::VectorXd y;
    poles.apply(x, y);
    const Eigen::VectorXd dense = loop.a * x;
    EXPECT_LT((y - dense).norm(), 1e-13 * loop.a.norm() * x.norm());
  }
}

TEST(LoopPoles, ALoopThatCouplesThePlantOtherwiseIsRefused) {
  const StateSpace plant = large_plant(7);
  LoopPoles poles(plant);
  Loop loop = close_loop(plant, 8);
  ASSERT_TRUE(poles.set_loop(loop.a, loop.first));
  // Two modes coupled directly, not through an input or output.
  loop.a(loop.first + 20, loop.first + 41) += 0.3;
  EXPECT_FALSE(poles.set_loop(loop.a, loop.first));
  Eigen::VectorXcd values;
  EXPECT_FALSE(poles.eigenvalues(values));
}

}  // namespace
}  // namespace aerotune
