// The blocked step response against the sample-by-sample recurrence
// (simulate): two code paths for the same numbers, to rounding.
#include "aerotune/lti/blocked_step.hpp"

#include <gtest/gtest.h>

#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/simulate.hpp"
#include "lti/test_systems.hpp"

namespace aerotune {
namespace {

// max_k |y_blocked - y_simulate| / max_k |y_simulate|, over every output.
double relative_gap(const StateSpace& sys, int steps, double size, int* block = nullptr) {
  const BlockedStep blocked(sys.a(), steps, sys.num_outputs());
  if (block) *block = blocked.block();
  const Eigen::MatrixXd y = blocked.response(sys.b().col(0), sys.c(), sys.d().col(0), size);
  const SimulationResult r = simulate(sys, Eigen::MatrixXd::Constant(steps, sys.num_inputs(), size));
  EXPECT_EQ(y.rows(), r.y.rows());
  EXPECT_EQ(y.cols(), r.y.cols());
  if (steps == 0) return 0.0;
  return (y - r.y).cwiseAbs().maxCoeff() / r.y.cwiseAbs().maxCoeff();
}

TEST(BlockedStep, MatchesTheRecurrenceOnStableSystems) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    for (int n : {1, 4, 34}) {
      const StateSpace c = testing::random_stable_system(n, 1, 2, seed);
      const StateSpace d = discretize(c, 0.01);
      int block = 0;
      EXPECT_LT(relative_gap(d, 1001, 1.0, &block), 1e-12) << "n " << n << " seed " << seed;
      EXPECT_EQ(block, 18);  // round(sqrt(1001 / 3))
      // A record shorter than, equal to and one past a block.
      for (int steps : {0, 1, 5, 18, 19}) EXPECT_LT(relative_gap(d, steps, -0.3), 1e-13) << steps;
    }
  }
}

TEST(BlockedStep, FollowsAGrowingResponseAsTheRecurrenceDoes) {
  // An unstable mode (|z| = 1.01): the gap stays relative to the growth.
  Eigen::MatrixXd a(2, 2);
  a << 1.01, 0.2, 0.0, 0.9;
  const StateSpace sys(a, Eigen::MatrixXd::Constant(2, 1, 1.0), Eigen::MatrixXd::Identity(2, 2),
                       Eigen::MatrixXd::Zero(2, 1), 0.01);
  EXPECT_LT(relative_gap(sys, 1001, 1.0), 1e-11);
}

}  // namespace
}  // namespace aerotune
