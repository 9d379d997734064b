// Algebraic loops through the plant's direct feedthrough (a Tustin plant
// under a static or proper controller): the closed loop against the
// linear-fractional closed form, its derivatives against finite
// differences, the time-domain realisation against the frequency-domain
// evaluator, and an ill-posed loop reported.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "architecture/test_helpers.hpp"
#include "support/diagram_builders.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

using cd = std::complex<double>;
constexpr double kTs = 0.02;

StateSpace tustin(const StateSpace& continuous) {
  DiscretizationOptions options;
  options.method = DiscretizationMethod::kTustin;
  return discretize(continuous, kTs, options);
}

// A continuous two-state plant, inputs [w1 w2 u1 u2], outputs [z1 z2 y1 y2],
// whose Tustin discretisation has u -> y feedthrough.
StateSpace mimo_plant() {
  Eigen::MatrixXd a(2, 2), b(2, 4), c(4, 2), d = Eigen::MatrixXd::Zero(4, 4);
  a << -1.0, 0.4, -0.3, -2.0;
  b << 1.0, 0.0, 0.5, -0.2, 0.2, 1.0, 0.1, 0.8;
  c << 1.0, 0.0, 0.0, 1.0, 1.0, 0.5, -0.4, 1.0;
  d(0, 2) = 0.3;  // z1 = ... + 0.3 u1
  d(1, 3) = -0.2;
  return StateSpace(a, b, c, d);
}

Architecture sof(const StateSpace& discrete_plant, const Eigen::MatrixXd& k) {
  Architecture arch = testing::static_output_feedback(discrete_plant, 2, 2, 2, 2, kTs);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      arch.set_parameter(arch.parameter_index("K.K" + std::to_string(i + 1) + "_" + std::to_string(j + 1)),
                         k(i, j));
    }
  }
  return arch;
}

Eigen::MatrixXd gain_matrix() {
  Eigen::MatrixXd k(2, 2);
  k << -0.8, 0.3, 0.25, -1.4;
  return k;
}

TEST(AlgebraicLoop, StaticGainAroundTustinPlantMatchesTheLinearFractionalForm) {
  const StateSpace p = tustin(mimo_plant());
  ASSERT_GT(p.d().bottomRightCorner(2, 2).norm(), 1e-3);  // the loop is algebraic
  const Eigen::MatrixXd k = gain_matrix();
  const Architecture arch = sof(p, k);
  ASSERT_EQ(arch.algebraic_loops().size(), 1u);

  // u = K y, y = Cy x + Dyw w + Dyu u  =>  u = E (Cy x + Dyw w), E = (I - K Dyu)^-1 K.
  const Eigen::MatrixXd bw = p.b().leftCols(2), bu = p.b().rightCols(2);
  const Eigen::MatrixXd cz = p.c().topRows(2), cy = p.c().bottomRows(2);
  const Eigen::MatrixXd dzw = p.d().topLeftCorner(2, 2), dzu = p.d().topRightCorner(2, 2);
  const Eigen::MatrixXd dyw = p.d().bottomLeftCorner(2, 2), dyu = p.d().bottomRightCorner(2, 2);
  const Eigen::MatrixXd e = (Eigen::MatrixXd::Identity(2, 2) - k * dyu).inverse() * k;
  const StateSpace cl = arch.closed_loop(0, {"w1", "w2"}, {"z1", "z2", "u1", "u2", "y1", "y2"});
  ASSERT_EQ(cl.num_states(), 2);
  EXPECT_LT((cl.a() - (p.a() + bu * e * cy)).norm(), 1e-13);
  EXPECT_LT((cl.b() - (bw + bu * e * dyw)).norm(), 1e-13);
  EXPECT_LT((cl.c().topRows(2) - (cz + dzu * e * cy)).norm(), 1e-13);
  EXPECT_LT((cl.d().topRows(2) - (dzw + dzu * e * dyw)).norm(), 1e-13);
  EXPECT_LT((cl.c().middleRows(2, 2) - e * cy).norm(), 1e-13);
  EXPECT_LT((cl.d().middleRows(2, 2) - e * dyw).norm(), 1e-13);
  // y = Cy x + Dyw w + Dyu u, with u as above.
  EXPECT_LT((cl.c().bottomRows(2) - (cy + dyu * e * cy)).norm(), 1e-13);
  EXPECT_LT((cl.d().bottomRows(2) - (dyw + dyu * e * dyw)).norm(), 1e-13);
}

TEST(AlgebraicLoop, DerivativesMatchFiniteDifferences) {
  Architecture arch = sof(tustin(mimo_plant()), gain_matrix());
  // Every gain moves the closed loop's A (none is vacuous here).
  const StateSpace base = arch.closed_loop(0, {"w1"}, {"z1"});
  for (int i = 0; i < arch.num_parameters(); ++i) {
    arch.set_parameter(i, arch.parameter(i).value + 0.1);
    EXPECT_GT((arch.closed_loop(0, {"w1"}, {"z1"}).a() - base.a()).norm(), 1e-4) << i;
    arch.set_parameter(i, arch.parameter(i).value - 0.1);
  }
  testing::expect_closed_loop_derivatives_match_finite_differences(
      arch, 0, {"w1", "u2"}, {"z1", "z2", "u1", "y2"}, 1e-7);
}

// r -> (+) -> k -> u -> Tustin(a/(s+a)) -> y, e = r - y: the loop runs
// through a sum, a gain and the plant, with an analysis point on it.
TEST(AlgebraicLoop, LoopThroughSeveralBlocksMatchesTheFrequencyEvaluator) {
  const double a = 30.0, k = 2.0;
  Diagram d = testing::unity_feedback(k, kTs);
  std::vector<std::unique_ptr<Block>> plants;
  const StateSpace g = tustin(testing::first_order(a));
  plants.push_back(testing::plant_block(g, kTs));
  const Architecture arch(std::move(d), std::move(plants), {"tustin"});
  ASSERT_EQ(arch.algebraic_loops().size(), 1u);
  EXPECT_EQ(arch.algebraic_loops()[0].second - arch.algebraic_loops()[0].first, 3);

  const StateSpace cl = arch.closed_loop(0, {"r", "u"}, {"y", "u"});
  const std::vector<double> grid = {0.5, 5.0, 50.0, 150.0};
  ClosedLoopFrequencyResponse fr(arch, {"r", "u"}, {"y", "u"}, grid);
  std::vector<Eigen::MatrixXcd> out;
  // Tustin of a/(s + a) at z: s = (2/Ts)(z - 1)/(z + 1).
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const cd z = std::polar(1.0, grid[i] * kTs);
    const cd s = (2.0 / kTs) * (z - 1.0) / (z + 1.0);
    const cd gz = a / (s + a);
    const Eigen::MatrixXcd h = frequency_response_dense(cl, grid[i]);
    EXPECT_NEAR(std::abs(h(0, 0) - k * gz / (1.0 + k * gz)), 0.0, 1e-12);  // T from r
    EXPECT_NEAR(std::abs(h(1, 1) - 1.0 / (1.0 + k * gz)), 0.0, 1e-12);     // S at u
    fr.evaluate(static_cast<int>(i), out);
    EXPECT_LT((out[0] - h).norm(), 1e-12) << grid[i];
  }
}

TEST(AlgebraicLoop, IllPosedLoopIsANumericalError) {
  const StateSpace p = tustin(mimo_plant());
  // K = Dyu^-1 makes I - K Dyu exactly singular.
  const Eigen::MatrixXd k = p.d().bottomRightCorner(2, 2).inverse();
  const Architecture arch = sof(p, k);
  try {
    arch.closed_loop(0, {"w1"}, {"z1"});
    FAIL() << "no error";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("algebraic loop"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("u1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace aerotune
